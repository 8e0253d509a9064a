"""Import multiple-choice questions from Markdown or OCR plain text written like the seed.

Recognised layout (line based; every element may carry stray ``#`` heading marks or ``**``):

* a question starts with its number: ``1.``, ``(9)``, ``2).``, ``Q1)``, ``Question 3:``;
  the stem runs on (several lines, blank lines and display math allowed) until the options;
* options ``(a)`` … ``(h)`` (also ``(c )``, ``a)``, ``A.``), one per line or several on a
  line (at least three when they share the question's line); an option continues on the
  next line unless a blank line intervenes;
* the answer inline after the options (``Ans: c``, ``Answer: (b)``, ``Correct answer: B``)
  or in a key section at the end (``Answers: 1-c 2-b`` or ``1. c`` lines under a
  ``Key``/``Answers`` heading); a question printed twice with the same number takes the key
  entries for that number in order;
* ``Explanation: …`` after the options becomes the item's explanation.

Numbered paragraphs without options and without an answer are prose and are skipped (the
chapter text before the questions); they are summarised as one ``info`` problem. A block
that looks like a question but is incomplete is an ``error`` problem at its line, and the
good blocks are still returned. Positions count every question block in document order,
so fixing a broken block later does not renumber (or re-identify) the others.

Lines are matched with regexes here rather than :mod:`quizgen.markup`, because the input is
not yet item text: it is a document whose *line structure* carries the meaning.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field

import pydantic

from quizgen.domain.items import Item, Option, SingleChoiceItem, Source
from quizgen.domain.ops import ensure_id
from quizgen.errors import ImportError_, Location, Problem
from quizgen.importers.registry import ImportResult, register

MAX_BYTES = 10 * 1024 * 1024
MAX_LINE = 20_000
BLANK = "____"

_HEADING = re.compile(r"^\s{0,3}#{1,6}(?:\s+|$)")
_BULLET = re.compile(r"^\s*[-*+]\s+(?=\(?[a-hA-H]\s*[).])")
_QUESTION = re.compile(
    r"""^\s*(?P<label>
        \(\s*(?P<n1>\d{1,4})\s*\)\.?
      | (?P<q>(?:Q(?:uestion)?|Que\.?|Ques\.?)\s*\.?\s*)(?P<n2>\d{1,4})\s*(?:[.):]|\)\.)?(?=\s|$)
      | (?P<n3>\d{1,4})\s*(?:\)\.?|\.(?!\d)|:(?!\d))
    )\s*(?P<rest>.*)$""",
    re.X | re.I,
)
_OPTION = re.compile(
    r"^\s*(?:\(\s*(?P<l1>[a-hA-H])\s*\)|(?P<l2>[a-hA-H])\s*[.)](?=\s))\s*(?P<rest>.*)$"
)
_INLINE_OPTION = re.compile(r"(?:^|(?<=\s))\(\s*([a-hA-H])\s*\)\s")
_ANSWER = re.compile(
    r"^\s*(?:Ans(?:wer)?s?|Correct\s+(?:answer|option|choice)|Right\s+answer)\s*(?:is)?"
    r"\s*[:.=)\-–]*\s*(?P<body>.*)$",
    re.I,
)
_ANSWER_LETTER = re.compile(r"\(?\s*([a-hA-H])\s*\)?(?=$|[\s,.;:/&)\-])")
_ANSWER_MORE = re.compile(
    r"\s*(?:,|;|/|&|\band\b|\bor\b)\s*\(?\s*([a-hA-H])\s*\)?(?=$|[\s,.;:/&)\-])", re.I
)
_LONE_LETTER = re.compile(r"^\s*\(?\s*[a-hA-H]\s*\)?\s*\.?\s*$")
_KEY_HEADING = re.compile(
    r"^\s*(?:answer\s*keys?|answers?|keys?|answer\s*sheet|solutions?|key\s+to\s+.*)\s*:?\s*$",
    re.I,
)
_KEY_PREFIX = re.compile(r"^\s*(?:answer\s*keys?|answers?|keys?)\s*[:\-–]\s*(?P<body>.+)$", re.I)
# one key entry such as "1-c", "13. (b)", "Q4: d"; matched at a position, on text whose
# whitespace runs are single spaces, so each attempt costs a bounded amount of work
_KEY_ENTRY = re.compile(
    r"(?:Q ?)?\(? ?(\d{1,4}) ?\)? ?[-.:)=–]? ?\(? ?([a-hA-H]) ?\)?(?=$|[ ,;|.])"
)
_KEY_SEP = re.compile(r"[ ,;|.]*")
_EXPLANATION = re.compile(
    r"^\s*(?:Explanation|Solution|Reason|Hint)\s*[:.\-–]\s*(?P<body>.*)$", re.I
)

_FIXED = re.compile(
    r"^(?:all|none|both|neither)\b|\b(?:of\s+the\s+above|of\s+these|of\s+them)\b"
    r"|\(\s*[a-h]\s*\)\s*(?:and|or|&)\s*\(\s*[a-h]\s*\)",
    re.I,
)
_HSPACE = re.compile(r"[ \t\u00a0]+")
_BOLD_LABEL = re.compile(r"^(\s*)(?:\*\*|__)([^*_\s][^*_]{0,24}?)(?:\*\*|__)(?=\s|$)")
_ESCAPED_NUMBER = re.compile(r"^(\s*\d{1,4})\\\.")
_BOLD_MD = re.compile(r"^\*\*((?:(?!\*\*).)+)\*\*$|^__((?:(?!__).)+)__$", re.S)
_FORTH = re.compile(
    r"(?<!and )(?<!back and )\b([Ff])orth\b(?=\s+(?:order|power|degree|root|rank|term|"
    r"quadrant|time|law|state|question|equation|option)\b|\s*$)"
)


# ---------------------------------------------------------------- text helpers


def _math_mask(text: str) -> list[bool]:
    """True for each character inside ``$…$`` or ``$$…$$`` (an escaped ``\\$`` is text)."""
    mask = [False] * len(text)
    i, inside, width = 0, False, 0
    while i < len(text):
        ch = text[i]
        if ch == "\\" and i + 1 < len(text):
            mask[i] = mask[i + 1] = inside
            i += 2
            continue
        if ch == "$":
            w = 2 if text.startswith("$$", i) else 1
            if not inside:
                inside, width = True, w
            elif w >= width:
                w = width
                inside = False
                for k in range(i, i + w):
                    mask[k] = True
                i += w
                continue
            for k in range(i, i + w):
                mask[k] = True
            i += w
            continue
        mask[i] = inside
        i += 1
    return mask


def _outside_math(text: str, pattern: re.Pattern[str], repl: str) -> str:
    mask = _math_mask(text)
    out: list[str] = []
    last = 0
    for m in pattern.finditer(text):
        if any(mask[m.start() : m.end()]):
            continue
        out.append(text[last : m.start()])
        out.append(repl)
        last = m.end()
    out.append(text[last:])
    return "".join(out)


_MATH_BLANK = re.compile(r"\$\s*(?:\\qquad|\\quad|\\_+|\\underline\{(?:\\qquad|\\quad|\s)*\})\s*\$")
_TEXT_BLANK = re.compile(r"\\qquad|-{3,}|_{3,}|…{2,}|\.{5,}")


def _normalise_blanks(text: str) -> str:
    text = _MATH_BLANK.sub(BLANK, text)
    text = _outside_math(text, _TEXT_BLANK, BLANK)
    # "written as____" → "written as ____"; keep a blank from touching words
    text = re.sub(rf"(?<=\w){re.escape(BLANK)}", " " + BLANK, text)
    text = re.sub(rf"{re.escape(BLANK)}(?=\w)", BLANK + " ", text)
    return re.sub(rf"(?:{re.escape(BLANK)}\s*){{2,}}", BLANK + " ", text).strip()


def _unwrap_command(text: str, command: str) -> str:
    """Replace ``\\command{X}`` by ``X`` (balanced braces)."""
    out: list[str] = []
    i = 0
    token = "\\" + command + "{"
    while True:
        j = text.find(token, i)
        if j < 0:
            out.append(text[i:])
            return "".join(out)
        out.append(text[i:j])
        k = j + len(token)
        depth = 1
        start = k
        while k < len(text) and depth:
            if text[k] == "{":
                depth += 1
            elif text[k] == "}":
                depth -= 1
            k += 1
        if depth:  # unbalanced: leave the rest untouched
            out.append(text[j:])
            return "".join(out)
        out.append(text[start : k - 1])
        i = k


def _has_bold_math(text: str) -> bool:
    return "\\boldsymbol{" in text or "\\mathbf{" in text or "\\bm{" in text


def _unbold(text: str) -> str:
    for _ in range(8):  # nested \boldsymbol{\boldsymbol{…}}: a few passes suffice
        before = text
        for cmd in ("boldsymbol", "mathbf", "bm"):
            text = _unwrap_command(text, cmd)
        if text == before:
            break
    return text


def _clean_text(text: str) -> str:
    text = unicodedata.normalize("NFC", text)
    text = _normalise_blanks(text)
    text = _FORTH.sub(lambda m: m.group(1) + "ourth", text)
    text = re.sub(r"[ \t]+", " ", text)
    text = re.sub(r"\n{3,}", "\n\n", text)
    return text.strip()


def _strip_marks(line: str) -> tuple[str, bool, bool]:
    """A line without heading marks, bullets and wrapping ``**``: (text, was_heading, bold)."""
    line = _HSPACE.sub(" ", line)  # also keeps every regex below linear on long blank runs
    heading = bool(_HEADING.match(line))
    text = _HEADING.sub("", line, count=1) if heading else line
    text = _BULLET.sub("", text, count=1)
    bold = False
    m = _BOLD_MD.match(text.strip())
    if m:
        text, bold = (m.group(1) or m.group(2)), True
    # "**1.** Stem", "**Ans:** c", "1\. Stem" (Markdown converters' escapes)
    text = _BOLD_LABEL.sub(r"\1\2", text, count=1)
    text = _ESCAPED_NUMBER.sub(r"\1.", text, count=1)
    return text.rstrip(), heading, bold


def _label_of(m: re.Match[str]) -> str:
    if m.group("n1"):
        return f"({int(m.group('n1'))})"
    if m.group("q"):
        word = m.group("q").strip().rstrip(".").strip()
        return f"{word} {int(m.group('n2'))}" if len(word) > 1 else f"{word}{int(m.group('n2'))}"
    return str(int(m.group("n3")))


def _number_of(m: re.Match[str]) -> int:
    return int(m.group("n1") or m.group("n2") or m.group("n3"))


def _split_inline_options(text: str, first: str) -> tuple[str, list[tuple[str, str]]]:
    """Split ``head (a) x (b) y`` into head and options, starting at letter ``first``."""
    mask = _math_mask(text)
    cuts: list[tuple[int, int, str]] = []
    expected = first
    for m in _INLINE_OPTION.finditer(text):
        letter = m.group(1).lower()
        if mask[m.start()] or letter != expected:
            continue
        cuts.append((m.start(), m.end(), letter))
        expected = chr(ord(expected) + 1)
    if not cuts:
        return text, []
    head = text[: cuts[0][0]].rstrip()
    opts: list[tuple[str, str]] = []
    for n, (_, end, letter) in enumerate(cuts):
        stop = cuts[n + 1][0] if n + 1 < len(cuts) else len(text)
        opts.append((letter, text[end:stop].strip()))
    return head, opts


def _answer_letters(body: str) -> list[str]:
    m = _ANSWER_LETTER.match(body.strip())
    if not m:
        return []
    letters = [m.group(1).lower()]
    rest = body.strip()[m.end() :]
    while True:
        more = _ANSWER_MORE.match(rest)
        if not more:
            break
        letters.append(more.group(1).lower())
        rest = rest[more.end() :]
    return letters


def _key_entries(text: str) -> list[tuple[int, str]] | None:
    """The entries of a line made only of key entries (``1-c 2-b``, ``13. b``), else None."""
    text = " ".join(text.split())
    out: list[tuple[int, str]] = []
    pos = 0
    while pos < len(text):
        m = _KEY_ENTRY.match(text, pos)
        if m is None:
            return None
        out.append((int(m.group(1)), m.group(2).lower()))
        sep = _KEY_SEP.match(text, m.end())
        pos = sep.end() if sep else m.end()
    return out or None


# ---------------------------------------------------------------- blocks


@dataclass
class _Opt:
    letter: str
    line: int
    parts: list[str]
    bold: bool = False


@dataclass
class _Block:
    label: str
    number: int
    line: int
    stem: list[str] = field(default_factory=list)
    options: list[_Opt] = field(default_factory=list)
    answers: list[tuple[str, int]] = field(default_factory=list)  # (letter, line)
    explanation: list[str] = field(default_factory=list)
    last_line: int = 0
    blank_after_option: bool = False
    closed: bool = False  # answer seen: further text is prose or explanation
    in_explanation: bool = False

    def is_question(self) -> bool:
        return bool(self.options or self.answers)


@dataclass
class _Scan:
    blocks: list[_Block] = field(default_factory=list)
    prose: list[int] = field(default_factory=list)
    key: list[tuple[int, str, int]] = field(default_factory=list)  # (number, letter, line)


def _scan(lines: list[str]) -> _Scan:
    scan = _Scan()
    cur: _Block | None = None
    in_key = False

    def close() -> None:
        nonlocal cur
        if cur is not None:
            scan.blocks.append(cur)
        cur = None

    for lineno, raw in enumerate(lines, start=1):
        text, heading, bold = _strip_marks(raw)
        if not text.strip():
            if cur is not None:
                if cur.options:
                    cur.blank_after_option = True
                elif cur.in_explanation:
                    cur.in_explanation = False
                else:
                    cur.stem.append("")
            continue

        if in_key:
            entries = _key_entries(text)
            if entries is not None:
                scan.key.extend((n, ltr, lineno) for n, ltr in entries)
                continue
            if not _QUESTION.match(text):
                scan.prose.append(lineno)
                continue
            in_key = False

        prefixed = _KEY_PREFIX.match(text)
        if prefixed and _key_entries(prefixed.group("body")) is not None:
            close()
            in_key = True
            scan.key.extend(
                (n, ltr, lineno) for n, ltr in _key_entries(prefixed.group("body")) or []
            )
            continue
        if _KEY_HEADING.match(text):
            close()
            in_key = True
            continue

        if cur is not None and (cur.options or cur.stem):
            ans = _ANSWER.match(text)
            if ans:
                body = ans.group("body")
                letters = _answer_letters(body)
                if not cur.options and not _LONE_LETTER.match(body):
                    letters = []  # "Answer a question…" in a stem is not an answer line
                if letters:
                    cur.answers.extend((ltr, lineno) for ltr in letters)
                    cur.closed = True
                    cur.in_explanation = False
                    continue

        if cur is not None and (cur.options or cur.closed):
            expl = _EXPLANATION.match(text)
            if expl:
                cur.explanation.append(expl.group("body"))
                cur.in_explanation = True
                continue
            if cur.in_explanation and not _QUESTION.match(text) and not heading:
                cur.explanation.append(text)
                continue

        opt = _OPTION.match(text)
        if opt and cur is not None and not cur.closed:
            letter = (opt.group("l1") or opt.group("l2")).lower()
            rest = opt.group("rest")
            nxt = chr(ord(letter) + 1)
            head, more = _split_inline_options(rest, nxt)
            cur.options.append(_Opt(letter, lineno, [head], bold))
            cur.options.extend(_Opt(ltr, lineno, [t], False) for ltr, t in more)
            cur.blank_after_option = False
            cur.last_line = lineno
            continue

        q = _QUESTION.match(text)
        if q:
            close()
            head, inline = _split_inline_options(q.group("rest"), "a")
            if len(inline) < 3:  # "Which of (a) and (b) …" in a stem is not an option list
                head, inline = q.group("rest"), []
            cur = _Block(_label_of(q), _number_of(q), lineno, [head] if head else [])
            cur.options.extend(_Opt(ltr, lineno, [t], False) for ltr, t in inline)
            cur.last_line = lineno
            continue

        if cur is not None and not heading and not cur.closed:
            if cur.options and not cur.blank_after_option:
                cur.options[-1].parts.append(text.strip())
                cur.last_line = lineno
                continue
            if not cur.options:
                cur.stem.append(text.strip())
                cur.last_line = lineno
                continue
        # anything else ends the current block and is prose
        if cur is not None and (cur.options or cur.closed):
            close()
        elif cur is not None:
            scan.prose.extend(range(cur.line, lineno))
            cur = None
        scan.prose.append(lineno)
    close()
    return scan


# ---------------------------------------------------------------- blocks → items


def _option_text(opt: _Opt) -> str:
    parts = [p for p in opt.parts if p.strip()]
    joined = "\n".join(parts) if any("$$" in p for p in parts) else " ".join(parts)
    return _clean_text(joined)


def _letters_range(opts: list[_Opt]) -> str:
    if not opts:
        return "none"
    return f"({opts[0].letter})–({opts[-1].letter})" if len(opts) > 1 else f"({opts[0].letter})"


class TextImporter:
    """``text``: MCQ documents in Markdown or OCR plain text (see the module docstring)."""

    name = "text"
    description = (
        "Markdown / OCR text: numbered questions, (a)–(d) options, 'Ans:' lines or an answer key"
    )

    def __init__(self, *, topic: str = "", language: str = "en", licence: str = "") -> None:
        self.topic = topic
        self.language = language
        self.licence = licence

    def read(self, data: bytes, *, filename: str) -> ImportResult:
        problems: list[Problem] = []
        text = _decode(data, filename, problems)
        lines = text.split("\n")
        if any(len(line) > MAX_LINE for line in lines):
            raise ImportError_(
                f"{filename}: a line longer than {MAX_LINE} characters: not a document"
            )
        from quizgen.importers.text2qti import Text2qtiImporter, looks_like_text2qti

        if looks_like_text2qti(text):
            problems.append(Problem("read as a text2qti quiz ('*b)' / '[*]' choices, '=' "
                                    "answers or a 'Quiz title:' line)", Location(filename, 1),
                                    severity="info"))
            return Text2qtiImporter(topic=self.topic, language=self.language,
                                    licence=self.licence).read_text(lines, filename, problems)
        scan = _scan(lines)
        questions = [b for b in scan.blocks if b.is_question()]
        prose = sorted(
            set(scan.prose)
            | {
                n
                for b in scan.blocks
                if not b.is_question()
                for n in range(b.line, b.last_line + 1)
            }
        )
        prose = [n for n in prose if lines[n - 1].strip()]
        key = _assign_key(scan.key, questions, filename, problems)
        result = ImportResult(problems=problems)
        for position, block in enumerate(questions, start=1):
            item = self._build(block, position, key.get(id(block), []), filename, problems)
            if item is None:
                result.skipped += 1
            else:
                result.items.append(item)
        if prose:
            problems.append(
                Problem(
                    f"skipped {len(prose)} line{'s' if len(prose) != 1 else ''} of prose "
                    f"(lines {prose[0]}–{prose[-1]})",
                    Location(filename, prose[0]),
                    severity="info",
                )
            )
        if not questions:
            problems.append(
                Problem(
                    "no questions found (expected numbered questions with options (a), (b), …)",
                    Location(filename, 1),
                )
            )
        problems.sort(key=lambda p: (p.location.line, p.severity != "error"))
        return result

    def _build(
        self,
        block: _Block,
        position: int,
        key_answers: list[tuple[str, int]],
        filename: str,
        problems: list[Problem],
    ) -> Item | None:
        where = Location(filename, block.line)
        label = f"question {block.label}"

        def error(msg: str, line: int = block.line) -> None:
            problems.append(Problem(f"{label}: {msg}", Location(filename, line)))

        stem = _clean_text("\n".join(block.stem).strip("\n"))
        if not stem:
            error("expected the question text after the number")
            return None
        if len(block.options) < 2:
            error(
                f"expected at least two options (a), (b), …; found {len(block.options)}",
                block.options[0].line if block.options else block.line,
            )
            return None
        letters = [o.letter for o in block.options]
        dupes = sorted({ltr for ltr in letters if letters.count(ltr) > 1})
        if dupes:
            error(f"option ({dupes[0]}) is given twice; expected each letter once")
            return None
        if letters != [chr(ord("a") + i) for i in range(len(letters))]:
            problems.append(
                Problem(
                    f"{label}: options are lettered {', '.join(letters)}; expected a, b, c, …",
                    where,
                    severity="warning",
                )
            )
        answers = list(block.answers) + key_answers
        texts = [_option_text(o) for o in block.options]
        md_bold = [i for i, t in enumerate(texts) if _BOLD_MD.match(t)]
        bold = [o.letter for i, o in enumerate(block.options) if o.bold or i in md_bold]
        if not answers and len(bold) == 1:
            answers = [(bold[0], block.line)]
            problems.append(
                Problem(
                    f"{label}: no answer given; took the bold option ({bold[0]})", where, "warning"
                )
            )
        distinct = sorted({ltr for ltr, _ in answers})
        if not distinct:
            error(
                "no answer: expected a line like 'Ans: c' after the options or an entry in an "
                "answer key",
                block.last_line or block.line,
            )
            return None
        if len(distinct) > 1:
            error(
                f"{len(distinct)} answers given ({', '.join(distinct)}); a single-choice question "
                "needs exactly one",
                answers[-1][1],
            )
            return None
        answer = distinct[0]
        if answer not in letters:
            error(
                f"answer ({answer}) names no option; the options are {_letters_range(block.options)}",
                answers[0][1],
            )
            return None

        # bold marking the key (**…** or OCR'd bold LaTeX): drop it where only the key has it
        correct_i = letters.index(answer)
        if md_bold == [correct_i]:
            m = _BOLD_MD.match(texts[correct_i])
            if m:
                texts[correct_i] = (m.group(1) or m.group(2)).strip()
        marked = [i for i, t in enumerate(texts) if _has_bold_math(t)]
        if marked == [correct_i] and not _has_bold_math(stem):
            texts[correct_i] = _unbold(texts[correct_i])
        options = [
            Option(
                text=t,
                correct=(i == correct_i),
                fixed_position=bool(_FIXED.search(t)),
            )
            for i, t in enumerate(texts)
        ]
        explanation = _clean_text("\n".join(block.explanation)) if block.explanation else ""
        try:
            item = SingleChoiceItem(
                stem=stem,
                options=options,
                explanation=explanation,
                topic=self.topic,
                language=self.language,
                licence=self.licence,
                source=Source(
                    document=filename, label=block.label, position=position, line=block.line
                ),
            )
        except pydantic.ValidationError as exc:
            msgs = "; ".join(
                str(e.get("msg", "")).removeprefix("Value error, ") for e in exc.errors()
            )
            error(f"not a valid question: {msgs}")
            return None
        return ensure_id(item)


def _assign_key(
    key: list[tuple[int, str, int]],
    questions: list[_Block],
    filename: str,
    problems: list[Problem],
) -> dict[int, list[tuple[str, int]]]:
    """Key entries per block: the k-th entry for number n goes to the k-th question n."""
    by_number: dict[int, list[_Block]] = {}
    for b in questions:
        by_number.setdefault(b.number, []).append(b)
    used: dict[int, int] = {}
    out: dict[int, list[tuple[str, int]]] = {}
    for number, letter, line in key:
        blocks = by_number.get(number, [])
        k = used.get(number, 0)
        used[number] = k + 1
        if k >= len(blocks):
            problems.append(
                Problem(
                    f"answer key entry {number}: no question {number} to go with it",
                    Location(filename, line),
                    severity="warning",
                )
            )
            continue
        out.setdefault(id(blocks[k]), []).append((letter, line))
    return out


def _decode(data: bytes, filename: str, problems: list[Problem]) -> str:
    if len(data) > MAX_BYTES:
        raise ImportError_(f"{filename}: larger than {MAX_BYTES // (1024 * 1024)} MB; refused")
    if b"\x00" in data:
        raise ImportError_(f"{filename}: binary data (NUL bytes), not a text document")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        try:
            text = data.decode("cp1252")
        except UnicodeDecodeError:
            raise ImportError_(
                f"{filename}: neither UTF-8 nor Windows-1252 text; refused"
            ) from None
        problems.append(
            Problem("not valid UTF-8; read as Windows-1252", Location(filename), "warning")
        )
    controls = sum(1 for ch in text if unicodedata.category(ch) == "Cc" and ch not in "\t\n\r\f")
    if controls > max(8, len(text) // 200):
        raise ImportError_(f"{filename}: {controls} control characters: binary data, not text")
    return text.replace("\r\n", "\n").replace("\r", "\n").replace("\f", "\n")


TEXT_IMPORTER = register(TextImporter())
