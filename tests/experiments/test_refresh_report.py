"""``reproduce.refresh_cartpole`` rewrites only the cart-pole parts of an existing REPORT.md."""

from __future__ import annotations

from benchmarks import reproduce

OLD = """# Reproducing

## The paper's claims against the measurements

| claim | measured | verdict |
|---|---|---|
| Cart-pole (old): a | 1 | agrees |
| Cart-pole (old): b | 2 | agrees |
| Non-Markov: c | 3 | agrees |

## 1. Noisy pole-and-cart

old section

## 2. Non-Markov decision problem

kept section

## Discussion: old

old discussion
"""


def test_refresh_replaces_section_1_the_cartpole_rows_and_the_discussion_only(tmp_path, monkeypatch):
    (tmp_path / "REPORT.md").write_text(OLD)
    discussion = tmp_path / "discussion.md"
    discussion.write_text("## Discussion: new\n\nnew discussion\n")
    monkeypatch.setattr(reproduce, "DISCUSSION", discussion)
    monkeypatch.setattr(reproduce, "cartpole_section",
                        lambda records: (["## 1. Noisy pole-and-cart", "", f"{len(records)} runs", ""],
                                         [["Cart-pole (new): d", "4", "partly"]]))
    text = reproduce.refresh_cartpole(tmp_path, [{}, {}])
    assert text == (tmp_path / "REPORT.md").read_text()
    assert "| Cart-pole (new): d | 4 | partly |\n| Non-Markov: c | 3 | agrees |" in text
    assert "Cart-pole (old)" not in text and "old section" not in text and "old discussion" not in text
    assert "## 1. Noisy pole-and-cart\n\n2 runs\n\n## 2. Non-Markov decision problem\n\nkept section" in text
    assert text.endswith("## Discussion: new\n\nnew discussion\n")
