"""The longest modules and functions of src/, in lines, against the house limits.

A module counts all its lines; a function counts from its ``def`` (decorators included) to its
last line, nested functions inside it included. Run from the repository root with
``python tools/sizes.py``; it prints the largest of each and everything over the limits.
"""

import ast
import sys
from pathlib import Path

MODULE_LIMIT = 600
FUNCTION_LIMIT = 120
SRC = Path(__file__).resolve().parents[1] / "src"


def module_sizes(src=SRC):
    """``{relative path: line count}`` of every Python file below ``src``."""
    return {str(p.relative_to(src)): len(p.read_text().splitlines()) for p in sorted(src.rglob("*.py"))}


def _functions(node, prefix, rel, sizes):
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            name = f"{prefix}{child.name}"
            if not isinstance(child, ast.ClassDef):
                first = min([child.lineno] + [d.lineno for d in child.decorator_list])
                sizes[f"{rel}:{name}"] = child.end_lineno - first + 1
            _functions(child, name + ".", rel, sizes)
        else:
            _functions(child, prefix, rel, sizes)


def function_sizes(src=SRC):
    """``{"path:qualified.name": line count}`` of every function and method below ``src``."""
    sizes = {}
    for path in sorted(src.rglob("*.py")):
        _functions(ast.parse(path.read_text()), "", str(path.relative_to(src)), sizes)
    return sizes


def main():
    modules, functions = module_sizes(), function_sizes()
    big_module = max(modules, key=modules.get)
    big_function = max(functions, key=functions.get)
    print(f"largest module: {big_module} ({modules[big_module]} lines, limit {MODULE_LIMIT})")
    print(f"largest function: {big_function} ({functions[big_function]} lines, limit {FUNCTION_LIMIT})")
    over = [(n, f"module {m}") for m, n in modules.items() if n > MODULE_LIMIT]
    over += [(n, f"function {f}") for f, n in functions.items() if n > FUNCTION_LIMIT]
    for n, what in sorted(over, reverse=True):
        print(f"over: {what} ({n} lines)")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
