#!/usr/bin/env python3
"""Turns a C++ header's documentation comments from `//` into Doxygen's `///` form.

Usage:
    docs/dev/doxygen_comments.py [--check | --diff] HEADER...

The headers of this project are documented with plain `//` comments, which Doxygen does not
read. This script rewrites, in place, only the comments that document something, and leaves
every other comment and every code token as it is:

- the comment block at the top of a file (before any code) becomes a `/// @file` block;
- a block of `//` lines directly followed (no blank line between) by a declaration in a
  namespace, class, struct or enum body becomes `///`;
- a trailing `//` comment after a complete declaration on one line (a member, a function, an
  enumerator) becomes `///<`, and so do the comment lines below it aligned with it (its
  continuation);
- a word of a converted comment that holds a `<name>` (`planner.<kind>.*`) is put in
  backticks, since Doxygen would read it as an HTML tag;
- everything else stays `//`: comments inside function bodies and parameter lists, section
  comments followed by a blank line, comments before `#include` lines, access specifiers,
  closing braces or namespaces, the text above a `// ----` separator line, comments after `}`,
  `// NOLINT` and the like.

It is idempotent: comments already in Doxygen form (`///`, `//!`, `///<`) are left alone, so it
can be run again on a file, e.g. after a header gains new declarations. Review its diff by eye:
it cannot know whether a comment directly above a declaration is about that declaration or
about the section that begins there.

Safety: before writing a file it checks that the code is unchanged, by comparing the file with
every comment removed (`g++ -fpreprocessed -E`, whitespace collapsed) before and after; it
refuses to write otherwise. It needs g++ for that (CXX overrides the compiler).

Options:
    --check  change nothing; exit 1 if some file would change (and name it)
    --diff   change nothing; print the unified diff of what would change
Exit status: 0 on success, 1 with --check when a file would change, 2 on an error (a file that
cannot be read, or a conversion that would change code).
"""

import difflib
import os
import re
import signal
import subprocess
import sys

SEPARATOR = re.compile(r"^\s*//\s*[-=*#/~]{3,}\s*$")
ACCESS = re.compile(r"^\s*(public|private|protected)\s*:")
SCOPE_KEYWORD = re.compile(r"\b(namespace|class|struct|union|enum)\b")
# Comments that tools read, or that are already Doxygen's: never touched.
KEEP = re.compile(r"^//(/|!)|^//\s*(NOLINT|clang-format|IWYU|pragma|TODO|FIXME|namespace\b)")


class Line:
    """One source line as the scanner saw it."""

    def __init__(self, text):
        self.text = text
        self.code = ""            # the code part, without comments
        self.comment_col = None   # column of a trailing or standalone `//` comment
        self.in_block_comment = False
        self.preproc = False
        self.start_ctx = None     # (brace kind, paren depth) at the start of the line
        self.end_ctx = None       # ... at the end of its code
        self.end_depth = 0        # brace depth at the end of the line
        self.start_depth = 0

    @property
    def kind(self):
        if self.preproc:
            return "preproc"
        if self.code.strip():
            return "code"
        if self.comment_col is not None:
            return "comment"
        if self.in_block_comment or "/*" in self.text:
            return "other"
        return "blank"


def scan(lines):
    """Splits each line into code and comment, tracking braces and parentheses across lines."""
    stack = []          # brace kinds: "scope", "enum" or "code"
    paren = 0
    statement = ""      # code since the last ; { or } (to tell what a { opens)
    in_block = False
    continued_preproc = False
    result = []
    for text in lines:
        line = Line(text)
        line.start_ctx = (stack[-1] if stack else "scope", paren)
        line.start_depth = len(stack)
        line.in_block_comment = in_block
        stripped = text.lstrip()
        if continued_preproc or (not in_block and stripped.startswith("#")):
            line.preproc = True
            continued_preproc = text.rstrip().endswith("\\")
            line.end_ctx = line.start_ctx
            line.end_depth = len(stack)
            result.append(line)
            continue
        code = []
        i, n = 0, len(text)
        while i < n:
            c = text[i]
            if in_block:
                end = text.find("*/", i)
                if end < 0:
                    i = n
                else:
                    in_block = False
                    i = end + 2
                    code.append(" ")
                continue
            if text.startswith("//", i):
                line.comment_col = i
                break
            if text.startswith("/*", i):
                in_block = True
                i += 2
                continue
            if c in "\"'":
                # A string or character literal (no raw strings in these headers: checked by g++).
                j = i + 1
                while j < n and text[j] != c:
                    j += 2 if text[j] == "\\" else 1
                code.append(text[i:j + 1])
                statement += text[i:j + 1]
                i = j + 1
                continue
            if c == "(":
                paren += 1
            elif c == ")":
                paren = max(0, paren - 1)
            elif c == "{":
                if paren > 0:
                    kind = "code"
                elif re.search(r"\benum\b", statement) and "=" not in statement:
                    kind = "enum"
                elif SCOPE_KEYWORD.search(statement) and "(" not in statement and "=" not in statement:
                    kind = "scope"
                elif re.search(r'\bextern\s*"C(\+\+)?"\s*$', statement):
                    kind = "scope"
                else:
                    kind = "code"
                stack.append(kind)
                statement = ""
            elif c == "}":
                if stack:
                    stack.pop()
                statement = ""
            elif c == ";" and paren == 0:
                statement = ""
            if c not in "{};":
                statement += c
            code.append(c)
            i += 1
        statement += " "
        line.code = "".join(code)
        line.end_ctx = (stack[-1] if stack else "scope", paren)
        line.end_depth = len(stack)
        result.append(line)
    return result


def is_declaration_start(line):
    """Whether a comment directly above `line` documents it."""
    if line.kind != "code":
        return False
    kind, paren = line.start_ctx
    if kind == "code" or paren > 0:
        return False
    code = line.code.strip()
    if code.startswith("}") or ACCESS.match(code) or code.startswith(")"):
        return False
    if re.match(r"^(inline\s+)?namespace\b", code) or code.startswith("extern \"C"):
        return False
    if re.match(r"^(static_assert|using\s+namespace)\b", code):
        return False
    return True


def trailing_documents(line):
    """Whether the trailing comment of `line` documents the declaration on it."""
    if line.kind != "code" or line.comment_col is None:
        return False
    if line.text[line.comment_col:].startswith(("///", "//!")):
        return False
    kind, paren = line.start_ctx
    if kind == "code" or paren > 0 or line.end_ctx[1] > 0:
        return False
    if line.end_ctx[0] == "code" and line.end_depth > line.start_depth:
        return False  # an inline body opened here and still open
    if line.end_depth != line.start_depth:
        return False
    code = line.code.strip()
    if code.startswith("}") or ACCESS.match(code):
        return False
    if kind == "enum":
        return True
    return code.endswith((";", ","))


def quote_tags(text):
    """Puts in backticks each word outside backticks that holds a <name>, such as
    planner.<kind>.*, which Doxygen would otherwise read as an HTML tag (and warn of)."""
    parts = text.split("`")
    for k in range(0, len(parts), 2):  # the even parts are outside code spans
        def wrap(m):
            word = m.group(0)
            lead = len(word) - len(word.lstrip("("))
            body = word[lead:]
            tail = len(body) - len(body.rstrip(".,;:)"))
            core = body[:len(body) - tail] if tail else body
            if not re.search(r"<[A-Za-z_/!]", core):
                return word
            return word[:lead] + "`" + core + "`" + body[len(core):]
        parts[k] = re.sub(r"\S*<[A-Za-z_/!]\S*", wrap, parts[k])
    return "`".join(parts)


def convert_comment(text, col, marker):
    """Rewrites the `//` at `col` as `marker` (`///` or `///<`), keeping the text after it
    (words with a <name> quoted, see quote_tags)."""
    rest = text[col + 2:]
    if rest and not rest.startswith(" "):
        rest = " " + rest
    return text[:col] + marker + quote_tags(rest)


def convert(source):
    lines = source.split("\n")
    info = scan(lines)
    out = list(lines)
    n = len(info)

    def standalone(i):
        ln = info[i]
        if ln.kind != "comment" or ln.in_block_comment:
            return False
        return not KEEP.match(ln.text[ln.comment_col:])

    def already_doxygen(i):
        ln = info[i]
        return ln.kind == "comment" and ln.text[ln.comment_col:].startswith(("///", "//!"))

    # Trailing comments first, so that their continuation lines can follow them.
    trailing = {}
    for i, ln in enumerate(info):
        if trailing_documents(ln) and not KEEP.match(ln.text[ln.comment_col:]):
            out[i] = convert_comment(ln.text, ln.comment_col, "///<")
            trailing[i] = ln.comment_col
    first_code = next((i for i, ln in enumerate(info) if ln.kind in ("code", "preproc")), n)
    i = 0
    while i < n:
        if not standalone(i):
            i += 1
            continue
        # A block: consecutive standalone comment lines at one column.
        col = info[i].comment_col
        j = i
        while j + 1 < n and standalone(j + 1) and info[j + 1].comment_col == col:
            j += 1
        block = range(i, j + 1)
        prev = i - 1
        ctx = info[i].start_ctx
        if prev in trailing and trailing[prev] == col:
            for k in block:
                out[k] = convert_comment(info[k].text, col, "///<")
                trailing[k] = col
        elif j < first_code and not any(already_doxygen(k) for k in range(0, i)):
            first = info[i].text
            out[i] = first[:col] + "/// @file\n" + convert_comment(first, col, "///")
            for k in range(i + 1, j + 1):
                out[k] = convert_comment(info[k].text, col, "///")
        elif ctx[0] != "code" and ctx[1] == 0 and j + 1 < n and is_declaration_start(info[j + 1]):
            start = i
            for k in block:
                if SEPARATOR.match(info[k].text):
                    start = k + 1
            for k in range(start, j + 1):
                out[k] = convert_comment(info[k].text, col, "///")
        i = j + 1
    return "\n".join(out)


def stripped_code(text, path):
    """The text with comments removed by the compiler's own scanner, whitespace collapsed."""
    cxx = os.environ.get("CXX", "g++")
    try:
        run = subprocess.run([cxx, "-fpreprocessed", "-dD", "-E", "-P", "-x", "c++", "-"], input=text,
                             capture_output=True, text=True, check=False)
    except OSError as e:
        sys.exit(f"doxygen_comments.py: cannot run {cxx} to check {path}: {e}")
    if run.returncode != 0:
        sys.exit(f"doxygen_comments.py: {cxx} cannot read {path}:\n{run.stderr}")
    return " ".join(run.stdout.split())


def main(argv):
    mode = None
    paths = []
    for a in argv:
        if a in ("--check", "--diff"):
            mode = a
        elif a in ("-h", "--help"):
            print(__doc__)
            return 0
        elif a.startswith("-"):
            print(f"doxygen_comments.py: unknown option {a} (see --help)", file=sys.stderr)
            return 2
        else:
            paths.append(a)
    if not paths:
        print("doxygen_comments.py: no header given (see --help)", file=sys.stderr)
        return 2
    would_change = []
    for path in paths:
        try:
            with open(path, encoding="utf-8") as f:
                before = f.read()
        except (OSError, UnicodeDecodeError) as e:
            print(f"doxygen_comments.py: cannot read {path}: {e}", file=sys.stderr)
            return 2
        after = convert(before)
        if after == before:
            continue
        if stripped_code(before, path) != stripped_code(after, path):
            print(f"doxygen_comments.py: converting {path} would change its code; left as it is",
                  file=sys.stderr)
            return 2
        would_change.append(path)
        if mode == "--diff":
            sys.stdout.writelines(difflib.unified_diff(before.splitlines(True), after.splitlines(True),
                                                       "a/" + path, "b/" + path))
        elif mode is None:
            with open(path, "w", encoding="utf-8") as f:
                f.write(after)
            print(f"converted {path}")
    if mode == "--check" and would_change:
        for p in would_change:
            print(f"would convert {p}")
        return 1
    return 0


if __name__ == "__main__":
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # --diff | head ends quietly
    sys.exit(main(sys.argv[1:]))
