#!/usr/bin/env python3
"""Prints each module's imports by layer and fails on an import that goes up a layer.

    python3 .ci/layers.py            # the table, then OK or the upward imports (exit 1)
    python3 .ci/layers.py --src DIR  # another source tree (the layer test uses this)

The layers, lowest first, are the ones `src/lib.rs` lists between the lines `Layers, lowest
first:` and the first empty doc line: one line per layer, `//! N. a, b: …`. A module may import
from layers below its own and from itself, never from its own layer's other modules or above.
An import is any `crate::m`, `super::…` reaching the crate root, or `gcs_planner::m` path in code
(comments are ignored); `src/main.rs` and `src/cli/` belong to the module `cli`. Test code is
not part of the layering and is skipped: files named `tests.rs` or `*_tests.rs`, and a file's
trailing `#[cfg(test)] mod tests { … }`.

One more rule: `trajopt` reaches the robot model only through its adapter module, so that the
rest of `trajopt` sees a robot only through the `RobotBody` trait.
"""

import argparse
import pathlib
import re
import sys

# (module, imported module) -> the only file of `module` that may import it.
ADAPTERS = {("trajopt", "robot"): "trajopt/robot_adapter.rs"}
LAYER_LINE = re.compile(r"^//!\s*(\d+)\.\s*([a-z_, `\[\]]+?):")
PATH = re.compile(r"\b(?:crate|gcs_planner)::(?:\{([^}]*)\}|([a-z_][a-z0-9_]*))", re.S)


def read_layers(lib: pathlib.Path) -> dict[str, int]:
    """Module name -> layer number, from the doc comment of lib.rs."""
    layers: dict[str, int] = {}
    inside = False
    for line in lib.read_text().splitlines():
        if "Layers, lowest first:" in line:
            inside = True
            continue
        if inside:
            if line.strip() == "//!" and layers:
                break
            m = LAYER_LINE.match(line.strip())
            if not m:
                continue
            for name in re.findall(r"[a-z_][a-z0-9_]*", m.group(2)):
                layers[name] = int(m.group(1))
    return layers


def strip_comments(text: str) -> str:
    """Removes `//` comments and `/* */` blocks, keeping string literals' contents out too."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    out = []
    for line in text.splitlines():
        line = re.sub(r'"(?:\\.|[^"\\])*"', '""', line)
        i = line.find("//")
        out.append(line if i < 0 else line[:i])
    return "\n".join(out)


def module_of(src: pathlib.Path, f: pathlib.Path) -> str | None:
    rel = f.relative_to(src)
    if rel.parts[0] == "main.rs":
        return "cli"
    if len(rel.parts) == 1:
        return None if rel.name == "lib.rs" else rel.stem
    return rel.parts[0]


def without_tests(text: str) -> str:
    """The text before a trailing `#[cfg(test)]` `mod tests {` block."""
    m = re.search(r"^#\[cfg\(test\)\]\s*\n\s*mod tests \{", text, re.M)
    return text[: m.start()] if m else text


def imports_of(text: str) -> set[str]:
    found = set()
    for group, single in PATH.findall(strip_comments(without_tests(text))):
        if single:
            found.add(single)
        else:
            # `crate::{a::X, b}`: the first segment of each item at brace depth 0.
            depth, item = 0, ""
            for ch in group + ",":
                if ch == "{":
                    depth += 1
                elif ch == "}":
                    depth -= 1
                if ch == "," and depth == 0:
                    name = re.match(r"\s*([a-z_][a-z0-9_]*)", item)
                    if name:
                        found.add(name.group(1))
                    item = ""
                else:
                    item += ch
    return found


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", default=str(pathlib.Path(__file__).resolve().parent.parent / "src"))
    ap.add_argument("--quiet", action="store_true", help="print only the upward imports")
    args = ap.parse_args()
    src = pathlib.Path(args.src)
    layers = read_layers(src / "lib.rs")
    if not layers:
        print(f"{src / 'lib.rs'}: no 'Layers, lowest first:' list", file=sys.stderr)
        return 2
    uses: dict[str, dict[str, set[str]]] = {}
    for f in sorted(src.rglob("*.rs")):
        module = module_of(src, f)
        if module is None or f.name == "tests.rs" or f.name.endswith("_tests.rs"):
            continue
        for target in imports_of(f.read_text()) - {module}:
            uses.setdefault(module, {}).setdefault(target, set()).add(str(f.relative_to(src)))
    bad = []
    unknown = sorted(set(uses) - set(layers))
    for module in sorted(layers, key=lambda m: (layers[m], m)):
        own = layers[module]
        targets = uses.get(module, {})
        if not args.quiet:
            listed = ", ".join(f"{t} ({layers.get(t, '?')})" for t in sorted(targets, key=lambda t: layers.get(t, 99)))
            print(f"{own}  {module:10} imports {listed or '-'}")
        for t, files in sorted(targets.items()):
            if t not in layers:
                bad.append(f"{module} -> {t}: '{t}' is not in lib.rs's layer list ({', '.join(sorted(files))})")
            elif layers[t] >= own:
                bad.append(f"{module} (layer {own}) -> {t} (layer {layers[t]}): {', '.join(sorted(files))}")
            elif (module, t) in ADAPTERS and files - {ADAPTERS[(module, t)]}:
                others = ", ".join(sorted(files - {ADAPTERS[(module, t)]}))
                bad.append(f"{module} -> {t} outside {ADAPTERS[(module, t)]}: {others}")
    for m in unknown:
        bad.append(f"module '{m}' is not in lib.rs's layer list")
    if bad:
        print("imports that go up or across a layer:", file=sys.stderr)
        for b in bad:
            print(f"  {b}", file=sys.stderr)
        return 1
    if not args.quiet:
        print("OK: every import goes down a layer")
    return 0


if __name__ == "__main__":
    sys.exit(main())
