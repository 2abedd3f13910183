"""A small AST mutator for the labs' answer cells (issue 23): each mutant is one plausible slip.

Operators: an arithmetic operator swapped (+ -, * /, ** *), a comparison loosened or flipped,
a unary minus dropped, a numeric constant changed, a short string changed (its case swapped, or
emptied), the two arguments of a call swapped, a parameter with a default fixed to that default
(the argument ignored), a keyword argument of a call dropped, a branch removed (the ``if`` always
or never taken), an ``abs`` removed, a loop bound changed (``range(n)`` to ``range(n - 1)``), the
caller's input changed in place before returning. Mutants are enumerated in source order and,
past ``cap``, sampled evenly, so the same answer always gives the same mutants.

>>> src = "def f(x, tol=1e-9):\\n    return abs(x - 1) <= tol\\n"
>>> [m.label for m in mutants(src)][:3]
['def f: input changed in place', 'def f: tol fixed to its default', 'line 2:11: <= -> <']
"""

from __future__ import annotations

import ast
import copy
from dataclasses import dataclass

_BIN = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult,
        ast.Pow: ast.Mult, ast.FloorDiv: ast.Div, ast.Mod: ast.FloorDiv,
        ast.BitXor: ast.BitOr, ast.LShift: ast.RShift, ast.BitAnd: ast.BitOr}
_CMP = {ast.Lt: (ast.LtE, ast.Gt), ast.LtE: (ast.Lt, ast.GtE), ast.Gt: (ast.GtE, ast.Lt),
        ast.GtE: (ast.Gt, ast.LtE), ast.Eq: (ast.NotEq,), ast.NotEq: (ast.Eq,),
        ast.Is: (ast.IsNot,), ast.IsNot: (ast.Is,)}
_SYM = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**",
        ast.FloorDiv: "//", ast.Mod: "%", ast.BitXor: "^", ast.BitOr: "|", ast.LShift: "<<",
        ast.RShift: ">>", ast.BitAnd: "&", ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">",
        ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!=", ast.Is: "is", ast.IsNot: "is not"}


@dataclass(frozen=True)
class Mutant:
    label: str  # "line 4: + -> -": what was changed, where (lines of the answer cell)
    source: str


def _sites(tree: ast.AST) -> list[tuple[str, ast.AST, object]]:
    """(label, node, variant) for every mutation the tree offers, in source order."""
    out: list[tuple[str, ast.AST, object]] = []
    defaults = {id(d) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef)
                for d in f.args.defaults}
    docs = {id(f.body[0].value) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef)
            and f.body and isinstance(f.body[0], ast.Expr)}
    specs = {id(n.format_spec) for n in ast.walk(tree) if isinstance(n, ast.FormattedValue)
             and n.format_spec is not None}
    docs |= {id(v) for n in ast.walk(tree) if isinstance(n, ast.JoinedStr) and id(n) not in specs
             for v in n.values}  # the words of a message, not what the program computes
    for node in ast.walk(tree):
        line = getattr(node, "lineno", 0)
        if isinstance(node, (ast.BinOp, ast.Compare, ast.Constant, ast.UnaryOp, ast.Call)):
            line = f"{line}:{node.col_offset}"  # type: ignore[assignment]
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            new = _BIN[type(node.op)]
            out.append((f"line {line}: {_SYM[type(node.op)]} -> {_SYM[new]}", node, ("op", new)))
        elif isinstance(node, ast.AugAssign) and type(node.op) in _BIN:
            new = _BIN[type(node.op)]
            out.append((f"line {line}: {_SYM[type(node.op)]}= -> {_SYM[new]}=", node,
                        ("op", new)))
        elif isinstance(node, ast.Compare):
            for i, op in enumerate(node.ops):
                for new in _CMP.get(type(op), ()):
                    out.append((f"line {line}: {_SYM[type(op)]} -> {_SYM[new]}", node,
                                ("cmp", i, new)))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and 0 < len(
                node.value) <= 4 and id(node) not in docs:
            new_s = node.value.swapcase() if node.value.swapcase() != node.value else ""
            out.append((f"line {line}: {node.value!r} -> {new_s!r}", node, ("const", new_s)))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            out.append((f"line {line}: unary minus dropped", node, ("unminus",)))
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float) and (
                id(node) not in defaults):
            new = node.value + 1 if node.value in (0, 1) or isinstance(node.value, int) \
                else node.value * 1.5
            out.append((f"line {line}: {node.value!r} -> {new!r}", node, ("const", new)))
        elif isinstance(node, ast.Call):
            fn = node.func
            name = fn.id if isinstance(fn, ast.Name) else fn.attr if isinstance(
                fn, ast.Attribute) else ""
            if name in ("abs", "fabs") and len(node.args) == 1:
                out.append((f"line {line}: {name} removed", node, ("unwrap",)))
            if name == "range" and node.args:
                out.append((f"line {line}: range bound - 1", node, ("range",)))
            if len(node.args) == 2 and not any(isinstance(a, ast.Starred) for a in node.args):
                out.append((f"line {line}: {name or 'call'} arguments swapped", node, ("swap",)))
            for k, kw in enumerate(node.keywords):
                if kw.arg is not None:
                    out.append((f"line {line}: keyword {kw.arg}= dropped", node, ("kwdrop", k)))
        elif isinstance(node, ast.If):
            out.append((f"line {line}: if always taken", node, ("if", True)))
            out.append((f"line {line}: if never taken", node, ("if", False)))
        elif isinstance(node, ast.IfExp):
            out.append((f"line {line}: conditional always true", node, ("ifexp", True)))
            out.append((f"line {line}: conditional always false", node, ("ifexp", False)))
        elif isinstance(node, ast.FunctionDef):
            args = node.args
            named = dict(zip([a.arg for a in args.args][-len(args.defaults):] if
                                args.defaults else [], args.defaults, strict=True))
            for name, default in named.items():
                out.append((f"def {node.name}: {name} fixed to its default", node,
                            ("fix", name, default)))
            if args.args:
                out.append((f"def {node.name}: input changed in place", node,
                            ("inplace", args.args[0].arg)))
    return sorted(out, key=lambda s: (getattr(s[1], "lineno", 0), getattr(s[1], "col_offset", 0),
                                      s[0]))


class _Fix(ast.NodeTransformer):
    def __init__(self, name: str, value: ast.AST) -> None:
        self.name, self.value = name, value

    def visit_Name(self, node: ast.Name) -> ast.AST:
        if node.id == self.name and isinstance(node.ctx, ast.Load):
            return copy.deepcopy(self.value)
        return node


_TOUCH = ast.parse(
    "try:\n    __p[0] = __p[0] + 1\nexcept Exception:\n    try:\n        __p[0][0] = "
    "__p[0][0] + 1\n    except Exception:\n        pass\n").body


class _Returns(ast.NodeTransformer):
    def __init__(self, param: str) -> None:
        self.param = param

    def visit_FunctionDef(self, node: ast.FunctionDef) -> ast.AST:
        return node  # nested functions keep their own returns

    def visit_Return(self, node: ast.Return) -> list[ast.AST]:
        touch = copy.deepcopy(_TOUCH)
        for n in ast.walk(touch[0]):
            if isinstance(n, ast.Name) and n.id == "__p":
                n.id = self.param
        keep = ast.parse("__r = None").body[0]
        keep.value = node.value or ast.Constant(None)  # type: ignore[attr-defined]
        return [keep, *touch, ast.parse("return __r").body[0]]


def _apply(node: ast.AST, variant: tuple) -> ast.AST | list[ast.AST] | None:
    kind = variant[0]
    if kind == "op":
        node.op = variant[1]()  # type: ignore[attr-defined]
    elif kind == "cmp":
        node.ops[variant[1]] = variant[2]()  # type: ignore[attr-defined]
    elif kind == "unminus":
        return node.operand  # type: ignore[attr-defined]
    elif kind == "const":
        node.value = variant[1]  # type: ignore[attr-defined]
    elif kind == "unwrap":
        return node.args[0]  # type: ignore[attr-defined]
    elif kind == "range":
        args = node.args  # type: ignore[attr-defined]
        i = 0 if len(args) == 1 else 1
        args[i] = ast.BinOp(args[i], ast.Sub(), ast.Constant(1))
    elif kind == "swap":
        node.args.reverse()  # type: ignore[attr-defined]
    elif kind == "kwdrop":
        del node.keywords[variant[1]]  # type: ignore[attr-defined]
    elif kind == "if":
        body = node.body if variant[1] else (node.orelse or [ast.Pass()])  # type: ignore
        return body
    elif kind == "ifexp":
        return node.body if variant[1] else node.orelse  # type: ignore[attr-defined]
    elif kind == "fix":
        node.body = [_Fix(variant[1], variant[2]).visit(s) for s in node.body]  # type: ignore
    elif kind == "inplace":
        node.body = [_Returns(variant[1]).visit(s) for s in node.body]  # type: ignore
        flat: list[ast.AST] = []
        for s in node.body:  # type: ignore[attr-defined]
            flat.extend(s if isinstance(s, list) else [s])
        node.body = flat  # type: ignore[attr-defined]
    return node


class _Swap(ast.NodeTransformer):
    def __init__(self, target: ast.AST, variant: tuple) -> None:
        self.target, self.variant = target, variant

    def generic_visit(self, node: ast.AST) -> ast.AST:
        if node is self.target:
            return _apply(node, self.variant)  # type: ignore[return-value]
        return super().generic_visit(node)


def _paths(tree: ast.AST) -> dict[int, ast.AST]:
    return {i: n for i, n in enumerate(ast.walk(tree))}


def mutants(source: str, cap: int | None = None) -> list[Mutant]:
    """The mutants of answer cell ``source`` (at most ``cap``, sampled evenly, deterministic)."""
    tree = ast.parse(source)
    order = {id(n): i for i, n in _paths(tree).items()}
    sites = _sites(tree)
    if cap is not None and len(sites) > cap:
        step = len(sites) / cap
        sites = [sites[int(i * step)] for i in range(cap)]
    out, seen = [], {ast.unparse(tree)}
    for label, node, variant in sites:
        fresh = ast.parse(source)
        target = _paths(fresh)[order[id(node)]]
        new = _Swap(target, variant).visit(fresh)
        ast.fix_missing_locations(new)
        text = ast.unparse(new)
        if text in seen:
            continue
        seen.add(text)
        out.append(Mutant(label, text + "\n"))
    return out
