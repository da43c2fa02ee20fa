"""Claim statements typeset as MathML: CasADi's printed expressions in the thesis's symbols.

CasADi prints an expression as infix text with shared subexpressions ``@1=..., @2=..., expr``,
``sq(a)`` for a² and ``2.*x`` for products. :func:`statement_mathml` parses that text, inlines the
shared subexpressions, and writes MathML (fractions, powers, roots, subscripts, Greek letters),
which browsers render without any script. Text that is not an expression is kept as words.
"""

import re
from dataclasses import dataclass
from html import escape

__all__ = ["parse", "to_mathml", "statement_mathml"]

_TOKEN = re.compile(r"\s*(?:(?P<num>\d+\.?\d*(?:e[+-]?\d+)?)|(?P<ref>@\d+)|(?P<name>[A-Za-z_]\w*)"
                    r"|(?P<op>[-+*/(),=]))")

_GREEK = {"alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "eps": "ε", "epsilon": "ε",
          "zeta": "ζ", "eta": "η", "theta": "θ", "kappa": "κ", "lambda": "λ", "lam": "λ",
          "mu": "μ", "nu": "ν", "xi": "ξ", "rho": "ρ", "sigma": "σ", "tau": "τ", "phi": "φ",
          "psi": "ψ", "omega": "ω", "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ", "Phi": "Φ"}
_ACCENT = {"tilde": "~", "hat": "^", "dot": "˙", "bar": "¯"}
_FUNCS = {"sin", "cos", "tan", "exp", "log", "tanh", "sinh", "cosh", "atan", "asin", "acos",
          "fabs", "sign"}


@dataclass(frozen=True)
class Node:
    """An expression tree node: ``kind`` in num, var, neg, +, -, *, /, call."""

    kind: str
    value: str = ""
    args: tuple = ()


class _Parser:
    def __init__(self, text):
        self.toks, pos = [], 0
        text = text.strip()
        while pos < len(text):
            m = _TOKEN.match(text, pos)
            if not m or m.end() == pos:
                raise ValueError(f"cannot read {text[pos:pos + 20]!r}")
            kind = m.lastgroup
            self.toks.append((kind, m.group(kind)))
            pos = m.end()
        self.i = 0
        self.refs = {}

    def peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else (None, None)

    def take(self, value=None):
        tok = self.peek()
        if tok[0] is None or (value is not None and tok[1] != value):
            raise ValueError(f"expected {value!r}, found {tok[1]!r}")
        self.i += 1
        return tok

    def top(self):
        # shared subexpressions first: @1=expr, @2=expr, ..., expr
        while (self.peek()[0] == "ref" and self.i + 1 < len(self.toks)
               and self.toks[self.i + 1][1] == "="):
            ref = self.take()[1]
            self.take("=")
            self.refs[ref] = self.sum()
            self.take(",")
        node = self.sum()
        if self.i != len(self.toks):
            raise ValueError("trailing text")
        return node

    def sum(self):
        node = self.product()
        while self.peek()[1] in ("+", "-"):
            op = self.take()[1]
            node = Node(op, args=(node, self.product()))
        return node

    def product(self):
        node = self.unary()
        while self.peek()[1] in ("*", "/"):
            op = self.take()[1]
            node = Node(op, args=(node, self.unary()))
        return node

    def unary(self):
        if self.peek()[1] == "-":
            self.take()
            inner = self.unary()
            return Node("num", "-" + inner.value) if inner.kind == "num" else Node("neg", args=(inner,))
        return self.atom()

    def atom(self):
        kind, val = self.take()
        if kind == "num":
            return Node("num", val)
        if kind == "ref":
            if val not in self.refs:
                raise ValueError(f"undefined {val}")
            return self.refs[val]
        if kind == "name":
            if self.peek()[1] == "(":
                self.take("(")
                arg = self.sum()
                self.take(")")
                return Node("call", val, (arg,))
            return Node("var", val)
        if val == "(":
            node = self.sum()
            self.take(")")
            return node
        raise ValueError(f"unexpected {val!r}")


def parse(text):
    """The expression tree of CasADi's printed text (``@n=`` definitions inlined)."""
    return _Parser(text).top()


def _num(value):
    v = float(value)
    text = f"{v:.6g}"
    if "e" in text:
        mant, exp = text.split("e")
        return f"<mrow><mn>{mant}</mn><mo>·</mo><msup><mn>10</mn><mn>{int(exp)}</mn></msup></mrow>"
    if text.startswith("-"):
        return f"<mrow><mo>−</mo><mn>{text[1:]}</mn></mrow>"
    return f"<mn>{text}</mn>"


def _symbol(name):
    """``x1`` → x₁, ``xb_0`` → x̄₀, ``theta_tilde`` → θ̃, ``k3`` → k₃, ``eps_0`` → ε₀."""
    parts = name.split("_")
    base, sub, accent = parts[0], "", ""
    for p in parts[1:]:
        if p in _ACCENT:
            accent = _ACCENT[p]
        else:
            sub += p
    m = re.fullmatch(r"([A-Za-z]+?)(\d+)", base)
    if m and base not in _GREEK:
        base, sub = m.group(1), m.group(2) + sub
    if len(base) == 2 and base[1] == "b" and base[0] not in "ab":  # xb: x-bar (shifted states)
        base, accent = base[0], "¯"
    base = _GREEK.get(base, base)
    out = f"<mi>{escape(base)}</mi>"
    if accent:
        out = f'<mover accent="true">{out}<mo>{accent}</mo></mover>'
    if sub:
        out = f"<msub>{out}<mn>{escape(sub)}</mn></msub>"
    return out


_PREC = {"+": 1, "-": 1, "neg": 2, "*": 3, "/": 4, "pow": 5, "atom": 6}


def _prec(node):
    if node.kind in ("+", "-", "*", "neg"):
        return _PREC[node.kind]
    if node.kind == "/":
        return _PREC["atom"]  # a fraction bar groups by itself
    if node.kind == "num" and node.value.startswith("-"):
        return _PREC["neg"]
    if node.kind == "call" and node.value == "sq":
        return _PREC["pow"]
    return _PREC["atom"]


def _paren(inner):
    return f"<mrow><mo>(</mo>{inner}<mo>)</mo></mrow>"


def _wrap(node, at_least):
    out = _ml(node)
    return _paren(out) if _prec(node) < at_least else out


def _negated(node):
    """The positive part of a negative number, a negation or a product led by a negative
    number; None for anything else."""
    if node.kind == "neg":
        return node.args[0]
    if node.kind == "num" and node.value.startswith("-"):
        return Node("num", node.value[1:])
    if node.kind == "*" and _negated(node.args[0]) is not None and node.args[0].kind == "num":
        return Node("*", args=(_negated(node.args[0]), node.args[1]))
    return None


def _ml(node):
    k = node.kind
    if k == "num":
        return _num(node.value)
    if k == "var":
        return _symbol(node.value)
    if k == "neg":
        return f"<mrow><mo>−</mo>{_wrap(node.args[0], _PREC['*'])}</mrow>"
    if k in ("+", "-"):
        a, b = node.args
        # a + (-b) and a - (-b) read as a − b and a + b
        if _negated(b) is not None:
            b, op = _negated(b), ("−" if k == "+" else "+")
        else:
            op = "+" if k == "+" else "−"
        right = _wrap(b, _PREC["+"] + (k == "-" and op == "−"))
        return f"<mrow>{_ml(a)}<mo>{op}</mo>{right}</mrow>"
    if k == "*":
        a, b = node.args
        if a.kind == "num" and a.value.startswith("-"):
            return _ml(Node("neg", args=(_negated(node),)))
        if a.kind == "num" and float(a.value) == 1.0:
            return _ml(b)
        sep = "<mo>&#x2062;</mo>" if a.kind == "num" and b.kind != "num" else "<mo>·</mo>"
        return f"<mrow>{_wrap(a, _PREC['*'])}{sep}{_wrap(b, _PREC['*'] + 1)}</mrow>"
    if k == "/":
        return f"<mfrac>{_ml(node.args[0])}{_ml(node.args[1])}</mfrac>"
    if k == "call":
        f, (arg,) = node.value, node.args
        if f == "sq":
            return f"<msup>{_wrap(arg, _PREC['atom'])}<mn>2</mn></msup>"
        if f == "sqrt":
            return f"<msqrt>{_ml(arg)}</msqrt>"
        if f == "fabs":
            return f"<mrow><mo>|</mo>{_ml(arg)}<mo>|</mo></mrow>"
        name = f if f in _FUNCS else escape(f)
        return f"<mrow><mi>{name}</mi><mo>&#x2061;</mo>{_paren(_ml(arg))}</mrow>"
    raise ValueError(f"unknown node {k}")


def to_mathml(text, display=False):
    """MathML of one CasADi expression; raises ValueError when ``text`` is not one."""
    attr = ' display="block"' if display else ""
    return f"<math{attr}>{_ml(parse(text))}</math>"


_EXTREMUM = re.compile(r"^(?P<kind>max|min|ratio-max) \((?P<expr>.*)\) over (?P<rest>.*)$")


def _expr_or_text(text):
    try:
        return to_mathml(text)
    except ValueError:
        return escape(text)


def statement_mathml(statement):
    """HTML of a claim statement: its expressions as MathML, the words around them as text.

    Statements of the forms ``E ≡ F``, ``E > 0 for x ≠ 0`` and ``max (E) over [a, b] ...`` are
    recognised; anything else is escaped text (never an error)."""
    m = _EXTREMUM.match(statement)
    if m:
        return (f"{escape(m['kind'])} of {_expr_or_text(m['expr'])} over {escape(m['rest'])}")
    if not re.search(r"[@*/(]", statement):  # words, not a printed expression
        return escape(statement)
    for rel, rel_ml in (("≡", "≡"), (">", "&gt;"), ("<", "&lt;"), ("≥", "≥"), ("≤", "≤")):
        lhs, found, rhs = statement.partition(f" {rel} ")
        if found:
            tail = " for x ≠ 0" if rhs.endswith(" for x ≠ 0") else ""
            rhs = rhs[: len(rhs) - len(tail)]
            return f"{_expr_or_text(lhs)} {rel_ml} {_expr_or_text(rhs)}{escape(tail)}"
    return escape(statement)
