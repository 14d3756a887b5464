"""MkDocs hook: a line starting with ``#`` and no space after it (``#12's table ...``, an issue number that a
paragraph's wrapping put first) is text, as in CommonMark and on GitHub, not a heading as Python-Markdown
reads it. Runs after ``pymdownx.snippets`` (so an included CHANGELOG.md is covered) and leaves fenced code
blocks alone."""

from __future__ import annotations

import re

from markdown import Extension
from markdown.preprocessors import Preprocessor

NOT_A_HEADING = re.compile(r"^(\s{0,3})#(?=[^#\s])")
FENCE = re.compile(r"^\s*(`{3,}|~{3,})")


class _Escape(Preprocessor):
    def run(self, lines: list[str]) -> list[str]:
        out, fence = [], None
        for line in lines:
            if match := FENCE.match(line):
                mark = match.group(1)
                if fence is None:
                    fence = mark
                elif mark.startswith(fence):
                    fence = None
            elif fence is None:
                line = NOT_A_HEADING.sub(r"\1\\#", line)
            out.append(line)
        return out


class CommonMarkHeadings(Extension):
    def extendMarkdown(self, md) -> None:
        md.preprocessors.register(_Escape(md), "commonmark_headings", 31.9)   # after snippets (32)


def on_config(config, **kwargs):
    config.markdown_extensions.append(CommonMarkHeadings())
    return config
