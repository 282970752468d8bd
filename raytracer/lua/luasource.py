"""Reading the Lua source of a call site, for error hints (lua/hints.py): a tokenizer, and
the argument expressions of the one call of a gr function or node method that Lua reports
at a line. Only the error path uses it. Anything it cannot be sure of is None."""
from __future__ import annotations

import re
from dataclasses import dataclass

KEYWORDS = frozenset("and break do else elseif end false for function goto if in local nil not or repeat "
                     "return then true until while".split())
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUMBER = re.compile(r"0[xX][0-9a-fA-F]*(?:\.[0-9a-fA-F]*)?(?:[pP][+-]?\d+)?|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_LONG_OPEN = re.compile(r"\[(=*)\[")
_OPERATORS = ("...", "..", "==", "~=", "<=", ">=", "//", "::", "<<", ">>")


@dataclass(frozen=True)
class Token:
    kind: str    # name, keyword, number, string, op
    text: str
    line: int


def _quoted_end(text: str, i: int) -> int:
    """The index after the string literal starting at text[i] (a quote), or -1."""
    q, j, n = text[i], i + 1, len(text)
    while j < n:
        c = text[j]
        if c == "\\":
            j += 2
        elif c == q:
            return j + 1
        elif c == "\n":
            return -1
        else:
            j += 1
    return -1


def tokens(text: str) -> list[Token] | None:
    """Lua 5.4 tokens with their lines; None for text that does not tokenize."""
    out, i, line, n = [], 0, 1, len(text)
    if text.startswith("#"):   # a shebang line
        i = text.find("\n") if "\n" in text else n
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif c in " \t\r\f\v":
            i += 1
        elif text.startswith("--", i):
            m = _LONG_OPEN.match(text, i + 2)
            if m:
                end = text.find("]" + m.group(1) + "]", m.end())
                if end < 0:
                    return None
                end += len(m.group(1)) + 2
            else:
                end = text.find("\n", i)
                end = n if end < 0 else end
            line += text.count("\n", i, end)
            i = end
        elif c == "[" and _LONG_OPEN.match(text, i):
            m = _LONG_OPEN.match(text, i)
            end = text.find("]" + m.group(1) + "]", m.end())
            if end < 0:
                return None
            end += len(m.group(1)) + 2
            out.append(Token("string", text[i:end], line))
            line += text.count("\n", i, end)
            i = end
        elif c in "\"'":
            end = _quoted_end(text, i)
            if end < 0:
                return None
            out.append(Token("string", text[i:end], line))
            line += text.count("\n", i, end)   # a backslash-newline inside
            i = end
        elif c.isdigit() or (c == "." and i + 1 < n and text[i + 1].isdigit()):
            m = _NUMBER.match(text, i)
            out.append(Token("number", m.group(0), line))
            i = m.end()
        elif c.isalpha() or c == "_":
            m = _NAME.match(text, i)
            word = m.group(0)
            out.append(Token("keyword" if word in KEYWORDS else "name", word, line))
            i = m.end()
        else:
            op = next((o for o in _OPERATORS if text.startswith(o, i)), c)
            out.append(Token("op", op, line))
            i += len(op)
    return out


@dataclass(frozen=True)
class CallSite:
    style: str                    # 'colon' (x:m(...)), 'dot' (x.m(...) or gr.f(...))
    args: list[list[Token]]       # the argument expressions, in order

    def last_is_single(self) -> bool:
        """Whether the last argument is surely one value (a call or ... may give any number)."""
        if not self.args:
            return True
        last = self.args[-1]
        if len(last) == 1:
            return last[0].text != "..."
        return last[0].text == "{" and _match_forward(last, 0) == len(last) - 1


def _match_forward(toks: list[Token], i: int) -> int:
    """The index of the bracket closing toks[i], or -1."""
    depth, opener = 0, toks[i].text
    closer = {"(": ")", "[": "]", "{": "}"}[opener]
    for j in range(i, len(toks)):
        t = toks[j]
        if t.kind == "op" and t.text in ("(", "[", "{"):
            depth += 1
        elif t.kind == "op" and t.text in (")", "]", "}"):
            depth -= 1
            if depth == 0:
                return j if t.text == closer else -1
    return -1


def _arguments(toks: list[Token], i: int) -> list[list[Token]] | None:
    """The argument expressions of the call arguments starting at toks[i]."""
    t = toks[i]
    if t.kind == "string":
        return [[t]]
    if t.text == "{":
        end = _match_forward(toks, i)
        return None if end < 0 else [toks[i:end + 1]]
    end = _match_forward(toks, i)
    if end < 0:
        return None
    args, current, depth = [], [], 0
    for tok in toks[i + 1:end]:
        if tok.kind == "op" and tok.text in ("(", "[", "{"):
            depth += 1
        elif tok.kind == "op" and tok.text in (")", "]", "}"):
            depth -= 1
        if depth == 0 and tok.kind == "op" and tok.text == ",":
            args.append(current)
            current = []
        else:
            current.append(tok)
    if current or args:
        args.append(current)
    return args if all(args) else None


def call_site(toks: list[Token], line: int, name: str, method: bool) -> CallSite | None:
    """The one call of `name` (a node method, x:name(...) or x.name(...); else gr.name(...))
    that Lua 5.4 reports at `line`: the line its arguments open on. None when the line has
    none, more than one, or one this cannot read (gr.name reached another way)."""
    found = []
    for k in range(1, len(toks) - 1):
        t, sep, nxt = toks[k], toks[k - 1], toks[k + 1]
        if t.kind != "name" or t.text != name or nxt.line != line:
            continue
        if sep.kind != "op" or sep.text not in (".", ":"):
            continue
        if not (nxt.kind == "string" or (nxt.kind == "op" and nxt.text in ("(", "{"))):
            continue
        if not method:
            is_gr = sep.text == "." and k >= 2 and toks[k - 2].kind == "name" and toks[k - 2].text == "gr" \
                and not (k >= 3 and toks[k - 3].kind == "op" and toks[k - 3].text in (".", ":"))
            if not is_gr:
                return None
        args = _arguments(toks, k + 1)
        if args is None:
            return None
        found.append(CallSite("colon" if sep.text == ":" else "dot", args))
    return found[0] if len(found) == 1 else None
