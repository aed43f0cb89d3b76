"""report.html pages: every link and image of every page resolves to a file of the output, and the markdown
aeroarm writes becomes the HTML tables, headings, lists and images it stands for."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path

import pytest

from aeroarm.io.report import markdown_html

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.links += [value for name, value in attrs if name in ("href", "src") and value]


def report_links(page: Path) -> list[str]:
    """Every href and src of ``page``, relative as written."""
    parser = _Links()
    parser.feed(page.read_text())
    return parser.links


def assert_links_resolve(folder: Path) -> int:
    """Every report.html below ``folder`` links only to files that exist; returns how many pages there are."""
    pages = sorted(folder.rglob("report.html"))
    for page in pages:
        links = report_links(page)
        assert links, page
        for link in links:
            assert "://" not in link and not link.startswith("/"), (page, link)  # relative: the folder moves whole
            assert (page.parent / link).is_file(), (page, link)
    return len(pages)


def test_a_compare_output_has_a_page_and_one_per_run_whose_links_resolve(tmp_path: Path) -> None:
    from aeroarm.cli import main

    out = tmp_path / "compare"
    assert main(["compare", "s1-setpoint", "--set", "duration_s=0.5", "--controllers", "wbc-qp,geometric",
                 "--out", str(out), "--quiet"]) == 0
    assert assert_links_resolve(out) == 3
    page = (out / "report.html").read_text()
    assert 'href="runs/wbc-qp/report.html"' in page and 'href="runs/geometric/report.html"' in page
    assert "<table>" in page and 'src="figures/compare_base_position.png"' in page
    run_page = (out / "runs" / "wbc-qp" / "report.html").read_text()
    assert "Metrics" in run_page and 'href="config.yaml"' in run_page and "status-ok" in run_page


def test_markdown_becomes_its_html() -> None:
    text = ("# Title\n\nSome `code` and **bold**.\n\n| a | b [mm] |\n|---|---|\n| 1 | 2 |\n\n- one\n  more\n- two\n\n"
            "![a [mm] figure](figures/x.png)\n")
    html = markdown_html(text)
    assert "<h1>Title</h1>" in html and "<code>code</code>" in html and "<strong>bold</strong>" in html
    assert "<table><tr><th>a</th><th>b [mm]</th></tr><tr><td>1</td><td>2</td></tr></table>" in html
    assert "<ul><li>one more</li><li>two</li></ul>" in html
    assert '<img alt="a [mm] figure" src="figures/x.png">' in html
