"""Claim statements typeset as MathML: CasADi's printed expressions in the thesis's symbols.

CasADi prints an expression as infix text with shared subexpressions ``@1=..., @2=..., expr``,
``sq(a)`` for a² and ``2.*x`` for products. :func:`statement_mathml` parses that text, inlines the
shared subexpressions, and writes MathML (fractions, powers, roots, subscripts, Greek letters),
which browsers render without any script. Text that is not an expression is kept as words.
"""

import re
from dataclasses import dataclass
from html import escape

__all__ = ["parse", "simplify", "to_mathml", "to_text", "statement_mathml", "statement_text"]

_TOKEN = re.compile(r"\s*(?:(?P<num>\d+\.?\d*(?:e[+-]?\d+)?)|(?P<ref>@\d+)|(?P<name>[A-Za-z_]\w*)"
                    r"|(?P<op><=|>=|==|!=|&&|\|\||[-+*/(),=?:<>!]))")

_GREEK = {"alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "eps": "ε", "epsilon": "ε",
          "zeta": "ζ", "eta": "η", "theta": "θ", "kappa": "κ", "lambda": "λ", "lam": "λ",
          "mu": "μ", "nu": "ν", "xi": "ξ", "rho": "ρ", "sigma": "σ", "tau": "τ", "phi": "φ",
          "psi": "ψ", "omega": "ω", "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ", "Phi": "Φ"}
_ACCENT = {"tilde": "~", "hat": "^", "dot": "˙", "bar": "¯"}
_FUNCS = {"sin", "cos", "tan", "exp", "log", "tanh", "sinh", "cosh", "atan", "asin", "acos",
          "fabs", "sign"}


@dataclass(frozen=True)
class Node:
    """An expression tree node: ``kind`` in num, var, neg, +, -, *, /, pow (``value`` the
    exponent), call, cmp (``value`` the relation), not, if (condition, then, else)."""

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
        node = self.compare()
        if self.peek()[1] == "?":  # CasADi's if_else: (c?a:b)
            self.take("?")
            then = self.sum()
            self.take(":")
            node = Node("if", args=(node, then, self.sum()))
        return node

    def compare(self):
        node = self.additive()
        while self.peek()[1] in ("<", "<=", ">", ">=", "==", "!=", "&&", "||"):
            op = self.take()[1]
            node = Node("cmp", op, (node, self.additive()))
        return node

    def additive(self):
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
        if self.peek()[1] == "!":
            self.take()
            return Node("not", args=(self.unary(),))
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
                args = [self.sum()]
                while self.peek()[1] == ",":
                    self.take(",")
                    args.append(self.sum())
                self.take(")")
                if val == "pow" and len(args) == 2 and args[1].kind == "num":
                    return Node("pow", args[1].value, (args[0],))
                return Node("call", val, tuple(args))
            return Node("var", val)
        if val == "(":
            node = self.sum()
            self.take(")")
            return node
        raise ValueError(f"unexpected {val!r}")


def parse(text):
    """The expression tree of CasADi's printed text (``@n=`` definitions inlined)."""
    return _Parser(text).top()


def _coef(node):
    """(c, rest) with ``node = c * rest`` for a number c (rest None when node is a number)."""
    if node.kind == "num":
        return float(node.value), None
    if node.kind == "*" and node.args[0].kind == "num":
        c, rest = _coef(node.args[1])
        return float(node.args[0].value) * c, rest
    return 1.0, node


def _power(node):
    """(base, exponent) with ``node = base ** exponent``."""
    if node.kind == "pow":
        return node.args[0], float(node.value)
    return node, 1.0


def _make_pow(base, n):
    return base if n == 1 else Node("pow", f"{n:g}", (base,))


def simplify(node):
    """The same expression written shorter: x·x² → x³, (x²)² → x⁴, 0.5·(2·y) → y, 1·y → y.

    Only exact rewrites (products of powers of one base, products of numbers), so the value is
    unchanged."""
    args = tuple(simplify(a) for a in node.args)
    node = Node(node.kind, node.value, args)
    if node.kind == "call" and node.value == "sq":
        node = Node("pow", "2", args)
    if node.kind == "pow":
        base, n = _power(args[0])
        return _make_pow(base, n * float(node.value))
    if node.kind == "*":
        (ca, ra), (cb, rb) = _coef(args[0]), _coef(args[1])
        c = ca * cb
        if ra is None and rb is None:
            return Node("num", f"{c:.12g}")
        if ra is not None and rb is not None:
            (ba, na), (bb, nb) = _power(ra), _power(rb)
            rest = _make_pow(ba, na + nb) if ba == bb else Node("*", args=(ra, rb))
        else:
            rest = ra if rb is None else rb
        return rest if c == 1 else Node("*", args=(Node("num", f"{c:.12g}"), rest))
    return node


def _num(value):
    v = float(value)
    text = f"{v:.6g}"
    if "e" in text:
        mant, exp = text.split("e")
        return f"<mrow><mn>{mant}</mn><mo>·</mo><msup><mn>10</mn><mn>{int(exp)}</mn></msup></mrow>"
    if text.startswith("-"):
        return f"<mrow><mo>−</mo><mn>{text[1:]}</mn></mrow>"
    return f"<mn>{text}</mn>"


def _symbol_parts(name):
    """``x1`` → (x, "", "1"), ``xb_0`` → (x, "¯", "0"), ``theta_tilde`` → (θ, "~", "")."""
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
    return _GREEK.get(base, base), accent, sub


def _symbol(name):
    """A variable as MathML: ``x1`` → x₁, ``xb_0`` → x̄₀, ``theta_tilde`` → θ̃, ``eps_0`` → ε₀."""
    base, accent, sub = _symbol_parts(name)
    out = f"<mi>{escape(base)}</mi>"
    if accent:
        out = f'<mover accent="true">{out}<mo>{accent}</mo></mover>'
    if sub:
        out = f"<msub>{out}<mn>{escape(sub)}</mn></msub>"
    return out


_COMBINING = {"~": "\u0303", "^": "\u0302", "˙": "\u0307", "¯": "\u0304"}
_SUBSCRIPT = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_RELATIONS = {"<=": "≤", ">=": "≥", "==": "=", "!=": "≠", "&&": "∧", "||": "∨"}


def _symbol_text(name):
    """A variable as Unicode text: x₁, x̄₀, θ̃, x_ref."""
    base, accent, sub = _symbol_parts(name)
    out = base + (_COMBINING[accent] if accent else "")
    if sub:
        out += sub.translate(_SUBSCRIPT) if sub.isdigit() else f"_{sub}"
    return out


_PREC = {"+": 1, "-": 1, "neg": 2, "*": 3, "/": 4, "pow": 5, "atom": 6}


def _prec(node):
    if node.kind in ("+", "-", "*", "neg"):
        return _PREC[node.kind]
    if node.kind == "/":
        return _PREC["atom"]  # a fraction bar groups by itself
    if node.kind == "num" and node.value.startswith("-"):
        return _PREC["neg"]
    if node.kind == "pow":
        return _PREC["pow"]
    if node.kind in ("cmp", "if"):
        return 0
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
        if a.kind == "num" and b.kind == "*":  # 2·(x·y) reads 2x·y
            return _ml(Node("*", args=(Node("*", args=(a, b.args[0])), b.args[1])))
        sep = "<mo>&#x2062;</mo>" if a.kind == "num" and b.kind != "num" else "<mo>·</mo>"
        return f"<mrow>{_wrap(a, _PREC['*'])}{sep}{_wrap(b, _PREC['*'] + 1)}</mrow>"
    if k == "/":
        return f"<mfrac>{_ml(node.args[0])}{_ml(node.args[1])}</mfrac>"
    if k == "pow":
        return f"<msup>{_wrap(node.args[0], _PREC['atom'])}{_num(node.value)}</msup>"
    if k == "cmp":
        rel = _RELATIONS.get(node.value, node.value)
        return f"<mrow>{_ml(node.args[0])}<mo>{escape(rel)}</mo>{_ml(node.args[1])}</mrow>"
    if k == "not":
        return f"<mrow><mo>¬</mo>{_wrap(node.args[0], _PREC['atom'])}</mrow>"
    if k == "if":
        c, a, b = (_ml(x) for x in node.args)
        return ("<mrow><mo>{</mo><mtable>"
                f"<mtr><mtd>{a}</mtd><mtd><mtext>if </mtext>{c}</mtd></mtr>"
                f"<mtr><mtd>{b}</mtd><mtd><mtext>otherwise</mtext></mtd></mtr></mtable></mrow>")
    if k == "call":
        f, arg = node.value, node.args[0]
        if f == "sqrt":
            return f"<msqrt>{_ml(arg)}</msqrt>"
        if f == "fabs":
            return f"<mrow><mo>|</mo>{_ml(arg)}<mo>|</mo></mrow>"
        name = f if f in _FUNCS else escape(f)
        inner = "<mo>,</mo>".join(_ml(a) for a in node.args)
        return f"<mrow><mi>{name}</mi><mo>&#x2061;</mo>{_paren(inner)}</mrow>"
    raise ValueError(f"unknown node {k}")


def _wrap_text(node, at_least):
    out = _text(node)
    prec = _PREC["/"] if node.kind == "/" else _prec(node)  # no fraction bar groups a/b here
    return f"({out})" if prec < at_least else out


def _text(node):
    """The expression as one line of Unicode (the plain-text twin of :func:`_ml`)."""
    k = node.kind
    if k == "num":
        v = f"{float(node.value):.6g}"
        return "−" + v[1:] if v.startswith("-") else v
    if k == "var":
        return _symbol_text(node.value)
    if k == "neg":
        return "−" + _wrap_text(node.args[0], _PREC["*"])
    if k in ("+", "-"):
        a, b = node.args
        if _negated(b) is not None:
            b, op = _negated(b), ("−" if k == "+" else "+")
        else:
            op = "+" if k == "+" else "−"
        return f"{_text(a)} {op} {_wrap_text(b, _PREC['+'] + (k == '-' and op == '−'))}"
    if k == "*":
        a, b = node.args
        if a.kind == "num" and a.value.startswith("-"):
            return _text(Node("neg", args=(_negated(node),)))
        if a.kind == "num" and float(a.value) == 1.0:
            return _text(b)
        if a.kind == "num" and b.kind == "*":  # 2·(x·y) reads 2x·y
            return _text(Node("*", args=(Node("*", args=(a, b.args[0])), b.args[1])))
        sep = "" if a.kind == "num" and b.kind in ("var", "call", "pow") else "·"
        return f"{_wrap_text(a, _PREC['*'])}{sep}{_wrap_text(b, _PREC['*'] + 1)}"
    if k == "/":
        return f"{_wrap_text(node.args[0], _PREC['pow'])}/{_wrap_text(node.args[1], _PREC['atom'])}"
    if k == "pow":
        n = f"{float(node.value):g}"
        sup = n.translate(_SUPERSCRIPT) if re.fullmatch(r"-?\d+", n) else f"^({n})"
        return _wrap_text(node.args[0], _PREC["atom"]) + sup
    if k == "cmp":
        return f"{_text(node.args[0])} {_RELATIONS.get(node.value, node.value)} {_text(node.args[1])}"
    if k == "not":
        return "¬" + _wrap_text(node.args[0], _PREC["atom"])
    if k == "if":
        c, a, b = (_text(x) for x in node.args)
        return f"({a} if {c}, else {b})"
    f, arg = node.value, node.args[0]
    if f == "sqrt":
        return f"√({_text(arg)})"
    if f == "fabs":
        return f"|{_text(arg)}|"
    return f"{f}({', '.join(_text(a) for a in node.args)})"


def to_mathml(text, display=False):
    """MathML of one CasADi expression; raises ValueError when ``text`` is not one."""
    attr = ' display="block"' if display else ""
    return f"<math{attr}>{_ml(simplify(parse(text)))}</math>"


_EXTREMUM = re.compile(r"^(?P<kind>max|min|ratio-max) \((?P<expr>.*)\) over (?P<rest>.*)$")


def _expr_or_text(text):
    try:
        return to_mathml(text)
    except ValueError:
        return escape(text)


def to_text(text):
    """One CasADi expression as a line of Unicode (x₁² − 2x₁·x₂); raises ValueError when
    ``text`` is not one."""
    return _text(simplify(parse(text)))


def _plain_or_text(text):
    try:
        return to_text(text)
    except ValueError:
        return text


def _statement(statement, expr, words, relations):
    m = _EXTREMUM.match(statement)
    if m:
        return f"{words(m['kind'])} of {expr(m['expr'])} over {words(m['rest'])}"
    if not re.search(r"[@*/(]", statement):  # words, not a printed expression
        return words(statement)
    for rel in ("≡", ">", "<", "≥", "≤"):
        lhs, found, rhs = statement.partition(f" {rel} ")
        if found:
            tail = " for x ≠ 0" if rhs.endswith(" for x ≠ 0") else ""
            rhs = rhs[: len(rhs) - len(tail)]
            return f"{expr(lhs)} {relations.get(rel, rel)} {expr(rhs)}{words(tail)}"
    return words(statement)


def statement_mathml(statement):
    """HTML of a claim statement: its expressions as MathML, the words around them as text.

    Statements of the forms ``E ≡ F``, ``E > 0 for x ≠ 0`` and ``max (E) over [a, b] ...`` are
    recognised; anything else is escaped text (never an error)."""
    return _statement(statement, _expr_or_text, escape, {">": "&gt;", "<": "&lt;"})


def statement_text(statement):
    """A claim statement as Unicode text (for Markdown and terminals): CasADi's printed
    expressions rewritten in the thesis's symbols; anything else unchanged (never an error)."""
    return _statement(statement, _plain_or_text, str, {})
