"""The code, docs, benchmarks and examples speak of what the project is, not of how it was made.

Words about the project's making (a ticket number, the instructions a change was written
to, a version of the code that no longer exists, a revision or line of development) belong
in CHANGELOG.md alone. This test reads every text file of ``src/``, ``docs/``,
``benchmarks/``, ``examples/``, ``README.md``, and the docstrings and comments of the tests,
and names each line that carries such a phrase.

A pattern here is a phrase, not a word: "yet" is refused unless the whole phrase is in
:data:`ALLOWED` (ordinary English about a run, such as tasks "not yet started"), and a
hexadecimal word counts as a revision only if it mixes letters and digits (a random seed is
decimal; a sha256 of data has 64 digits, more than a revision's 40).
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# Trees read whole (every text file) and the suffixes that are text written by people.
TREES = ("src", "docs", "benchmarks", "examples")
TEXT_SUFFIXES = {".py", ".md", ".toml", ".txt", ".rst", ".fis", ".cfg", ".ini"}

# Phrase -> why it is history. Case-insensitive.
PATTERNS: dict[str, str] = {
    r"\bissues?\s*#?\d+": "an issue number",
    r"\b(?:PR|pull request)\s*#?\d+": "a pull request number",
    r"(?:(?<=\s)|(?<=\()|^)#\d+\b": "an issue number",
    r"\bthe brief\b": "the instructions a change was written to",
    r"\bseed (?:paper|tuner)\b|\bthe seed's\b": "the paper is named by its title and authors",
    r"\bthis release\b": "a release is history (CHANGELOG.md)",
    r"\btoday'?s\b": "the code as it stands needs no date",
    r"\byet\b": "a feature is there or it is not",
    r"\b(?:this|the|a|main's|main)\s+branch\b": "a line of development",
    r"\bbefore merging\b": "a line of development",
    r"\bearlier (?:code|run|version|tree)\b": "a version of the code that is gone",
    r"\bmain's\b": "a line of development",
    r"\bthe issue(?:'s)?\b": "the ticket a change was written for",
    r"\b(?:the last|this|a|the) commit\b": "a revision",
    r"\bfixed in\b": "a revision",
    r"(?<![\w.-])[0-9a-f]{7,40}(?![\w.-])": "a revision",
}

# Ordinary English that matches a pattern above, as the exact phrase that is allowed.
ALLOWED = (
    "not yet finished",  # a sweep's tasks at Ctrl-C
    "not yet started",  # a sweep's tasks at Ctrl-C
)

COMPILED = [(re.compile(p, re.IGNORECASE), why) for p, why in PATTERNS.items()]
HEX_WORD = re.compile(r"\b[0-9a-f]{7,40}\b")


def _looks_like_revision(word: str) -> bool:
    """A hex word that mixes letters and digits (seeds are decimal, words are letters)."""
    return any(c.isdigit() for c in word) and any(c.isalpha() for c in word)


def _findings(line: str) -> list[str]:
    """The history phrases in one line of text, each with why it is refused."""
    found: list[str] = []
    masked = line
    for phrase in ALLOWED:
        masked = re.sub(re.escape(phrase), " " * len(phrase), masked, flags=re.IGNORECASE)
    for pattern, why in COMPILED:
        for match in pattern.finditer(masked):
            text = match.group(0)
            if why == "a revision" and HEX_WORD.fullmatch(text) and not _looks_like_revision(text):
                continue
            if why == "an issue number" and text.startswith("#"):
                # CSS colours (``color: #222``) and numbered markdown headings are not issues
                before = masked[: match.start()].rstrip()
                if before.endswith(":") or not before:
                    continue
            found.append(f"{text!r} ({why})")
    return found


def _text_files() -> list[Path]:
    files = [ROOT / "README.md"]
    for tree in TREES:
        files.extend(
            p for p in sorted((ROOT / tree).rglob("*")) if p.is_file() and p.suffix in TEXT_SUFFIXES
        )
    return files


def _test_prose(path: Path) -> list[tuple[int, str]]:
    """The lines of a test module's docstrings and comments (its code is not read)."""
    source = path.read_text(encoding="utf-8")
    lines: list[tuple[int, str]] = []
    previous = tokenize.NEWLINE
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type == tokenize.COMMENT:
            lines.append((token.start[0], token.string))
        elif token.type == tokenize.STRING and previous in (
            tokenize.NEWLINE,
            tokenize.NL,
            tokenize.INDENT,
            tokenize.DEDENT,
            tokenize.ENCODING,
        ):
            # a string standing alone as a statement: a docstring
            for offset, text in enumerate(token.string.splitlines()):
                lines.append((token.start[0] + offset, text))
        if token.type not in (tokenize.COMMENT, tokenize.NL):
            previous = token.type
    return lines


def _all_findings() -> list[str]:
    report: list[str] = []
    for path in _text_files():
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            for finding in _findings(line):
                report.append(f"{path.relative_to(ROOT)}:{number}: {finding}")
    for path in sorted((ROOT / "tests").rglob("*.py")):
        if path == Path(__file__).resolve():
            continue  # this module spells the patterns out
        for number, line in _test_prose(path):
            for finding in _findings(line):
                report.append(f"{path.relative_to(ROOT)}:{number}: {finding}")
    return report


def test_no_development_history_in_the_tree():
    findings = _all_findings()
    assert not findings, "history outside CHANGELOG.md:\n" + "\n".join(findings)


@pytest.mark.parametrize(
    "line",
    [
        "Issue 12's study.",
        "see #14 for the details",
        "(the brief's bound was 1e-4)",
        "The seed paper's gain tuner.",
        "the seed's gain tuner",
        "on the seed tuner's universe",
        "the loop's speed before this release",
        "keeps today's always-taut model",
        "its kernels have no full plant yet",
        "this branch before merging main's loop changes (commit `aaabbc2`)",
        "budget 500, earlier code",
        "e.g. ``git worktree add /tmp/old 109c5f4``",
        "The issue's goal of 20x is not met",
    ],
)
def test_each_kind_of_history_is_found(line):
    assert _findings(line)


@pytest.mark.parametrize(
    "line",
    [
        "tasks not yet started are cancelled",
        "rng = np.random.default_rng(20240611)",
        "sha256 3f1b0c9e2d4a5b6c7d8e9f00112233445566778899aabbccddeeff0011223344",
        "body { color: #222; }",
        "## 3 Results",
        "the decade-old facade",
        "the paper (Che, Gao, Zhang, Liu and Song) section 2.2",
    ],
)
def test_ordinary_text_is_not_history(line):
    assert not _findings(line)
