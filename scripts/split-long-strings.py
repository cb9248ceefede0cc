#!/usr/bin/env python3
"""Splits long Rust string literals at spaces with the `\\`-newline continuation.

A `\\` at the end of a line inside a (non-raw) string literal removes the newline and the
whitespace that starts the next line, at the lexer: the literal's value is unchanged, byte for
byte. This tool breaks literals on lines longer than the limit at a space followed by a non-space
(so no content whitespace is swallowed), never inside an escape sequence or a `{...}` format
placeholder, and leaves raw strings, byte strings, comments and char literals alone. rustfmt then
formats the statements it gave up on.

Usage: scripts/split-long-strings.py [--width N] FILE...
"""

import sys

WIDTH = 120


def scan(src):
    """Yields (start, end) of every normal string literal's contents (between the quotes)."""
    i, n = 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
        elif src.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if src.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif src.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif c in "rb" and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            # raw strings r"..", r#".."#, br".."; byte strings b".."; byte chars b'x'
            j = i + 1 if c == "r" else i + 1 + (src[i + 1 : i + 2] == "r")
            raw = c == "r" or src[i + 1 : i + 2] == "r"
            if raw:
                k = j
                while k < n and src[k] == "#":
                    k += 1
                if k < n and src[k] == '"':
                    close = '"' + "#" * (k - j)
                    e = src.find(close, k + 1)
                    i = n if e < 0 else e + len(close)
                    continue
                i += 1
            elif src[j : j + 1] == '"':
                i = skip_string(src, j)
            elif src[j : j + 1] == "'":
                i = skip_char(src, j)
            else:
                i += 1
        elif c == '"':
            e = skip_string(src, i)
            yield (i + 1, e - 1)
            i = e
        elif c == "'":
            i = skip_char(src, i)
        else:
            i += 1


def skip_string(src, i):
    """Index after the closing quote of the string starting at src[i] == '"'."""
    i += 1
    while i < len(src):
        if src[i] == "\\":
            i += 2
        elif src[i] == '"':
            return i + 1
        else:
            i += 1
    return i


def skip_char(src, i):
    """Index after a char literal at src[i] == "'", or after the quote of a lifetime."""
    if src[i + 1 : i + 2] == "\\":
        e = src.find("'", i + 2)
        return i + 1 if e < 0 else e + 1
    if src[i + 2 : i + 3] == "'":
        return i + 3
    return i + 1


def break_points(content):
    """Offsets in `content` after which a split is allowed (a space followed by a non-space,
    outside escapes and format placeholders)."""
    ok, k, depth = [], 0, 0
    while k < len(content):
        ch = content[k]
        if ch == "\\":
            k += 2
            continue
        if ch == "{":
            if content[k + 1 : k + 2] == "{":
                k += 2
                continue
            depth += 1
        elif ch == "}":
            if depth == 0 and content[k + 1 : k + 2] == "}":
                k += 2
                continue
            depth = max(0, depth - 1)
        elif ch == " " and depth == 0 and k + 1 < len(content) and content[k + 1] not in " \t\n\\":
            ok.append(k + 1)
        k += 1
    return ok


def split_file(src, width):
    out, last = [], 0
    for start, end in scan(src):
        content = src[start:end]
        if "\n" in content:
            continue
        line_start = src.rfind("\n", 0, start) + 1
        line_end = src.find("\n", end)
        line_end = len(src) if line_end < 0 else line_end
        if line_end - line_start <= width:
            continue
        line = src[line_start:start]
        indent = " " * (len(line) - len(line.lstrip(" ")) + 4)
        col = start - line_start  # column of the first content char
        pieces, pos = [], 0
        points = break_points(content)
        room = width - 1 - col
        while True:
            rest = len(content) - pos
            # the last piece carries the closing quote and what follows it on the line
            if rest + 1 <= room:
                break
            cands = [p for p in points if pos < p <= pos + room]
            if not cands:
                break
            cut = cands[-1]
            pieces.append(content[pos:cut])
            pos = cut
            room = width - 1 - len(indent)
        if not pieces:
            continue
        new = "".join(p + "\\\n" + indent for p in pieces) + content[pos:]
        out.append(src[last:start])
        out.append(new)
        last = end
    out.append(src[last:])
    return "".join(out)


def main():
    args = sys.argv[1:]
    width = WIDTH
    if args[:1] == ["--width"]:
        width, args = int(args[1]), args[2:]
    for path in args:
        with open(path, encoding="utf-8") as f:
            src = f.read()
        new = split_file(src, width)
        if new != src:
            with open(path, "w", encoding="utf-8") as f:
                f.write(new)


if __name__ == "__main__":
    main()
