"""Import cycles among snakepath's modules, counting imports inside functions.

grimp reads every ``import`` statement of a module's syntax tree, at module level or inside a
function, so a call-time import that closes a loop counts. A cycle is a strongly connected
component of more than one module (or a module importing itself). Run from the repository root
with ``PYTHONPATH=src python tools/import_cycles.py``; it prints the cycles and exits 1 if any.
"""

import sys

import grimp


def module_graph(package="snakepath"):
    """The import graph of ``package``: module -> set of modules it imports (inside the package)."""
    graph = grimp.build_graph(package, include_external_packages=False)
    return {m: set(graph.find_modules_directly_imported_by(m)) for m in graph.modules}


def cycles(graph):
    """The strongly connected components of more than one module, or a module importing itself.

    Tarjan's algorithm, iterative (the graph has a few hundred nodes, but no recursion limit).
    """
    index, low, on_stack, stack, found = {}, {}, set(), [], []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1 or node in graph.get(node, ()):
                    found.append(sorted(component))
    return found


def main():
    found = cycles(module_graph())
    for component in found:
        print(f"cycle of {len(component)} modules: " + ", ".join(component))
    print(f"{len(found)} import cycles")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
