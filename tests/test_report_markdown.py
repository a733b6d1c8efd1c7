"""The report's Markdown as a real renderer (markdown-it-py, CommonMark with GFM tables) reads it."""

import pytest

markdown_it = pytest.importorskip("markdown_it")


def render_tokens(text: str):
    return markdown_it.MarkdownIt("commonmark").enable("table").parse(text)


def tables(tokens) -> list[list[list[str]]]:
    """Each rendered table as rows of cell texts (header row first)."""
    out, rows, row, cell = [], None, None, False
    for tok in tokens:
        if tok.type == "table_open":
            rows = []
        elif tok.type == "table_close":
            out.append(rows)
        elif tok.type == "tr_open":
            row = []
        elif tok.type == "tr_close":
            rows.append(row)
        elif tok.type in ("th_open", "td_open"):
            cell = True
        elif tok.type == "inline" and cell:
            row.append(tok.content)
            cell = False
    return out


def paragraphs(tokens) -> list[str]:
    return [tokens[i + 1].content for i, t in enumerate(tokens) if t.type == "paragraph_open"]


def test_markdown_table_after_a_sentence_renders_as_a_table():
    from mbs.report import style
    text = "A sentence.\n\n" + style.markdown_table(["a", "b [N]"], [["x", -0.0], ["y", 1.5]])
    tok = render_tokens(text)
    assert paragraphs(tok) == ["A sentence."]
    assert tables(tok) == [[["a", "b [N]"], ["x", "0"], ["y", "1.5"]]]


def test_the_tractor_static_equilibrium_section_renders_its_table(tmp_path):
    from mbs import runs
    from mbs.report import tractor
    tok = render_tokens(tractor.statics(tmp_path, runs.static("tractor")))
    (para,) = paragraphs(tok)
    assert para.startswith("Total weight") and "|" not in para       # the table is not glued to the sentence
    (table,) = tables(tok)
    assert table[0] == ["tyre", "static load [N]", "share of weight [%]"]
    body = {r[0]: r[1:] for r in table[1:]}
    assert set(body) == {"front left", "front right", "rear left", "rear right", "sum"}     # vertical loads only
    assert all(not v.startswith("-0") for r in body.values() for v in r)      # no signed zero loads
    assert float(body["sum"][1]) == pytest.approx(100.0)
