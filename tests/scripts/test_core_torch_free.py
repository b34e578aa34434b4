#!/usr/bin/env python3
"""libban's core links no LibTorch and its headers include none: every source of ban_core (every
lib/*.cpp that CMakeLists.txt does not list as a torch source) and every libban header it reaches
must not include a LibTorch header (<torch/...>, <ATen/...>, <c10/...>), directly or through
another libban header. Exit 1 naming the include chain otherwise."""
import os, re, sys

root = os.environ.get("BAN_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
cmake = open(os.path.join(root, "CMakeLists.txt")).read()
block = re.search(r"set\(BAN_TORCH_SOURCES(.*?)\)", cmake, re.S).group(1).split()
torch_sources = {os.path.normpath(os.path.join(root, p)) for p in block}
include_re = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
torch_re = re.compile(r"^(torch|ATen|c10)/")

def includes(path):
    with open(path, encoding="utf-8") as f:
        return include_re.findall(f.read())

def resolve(kind, name, here):
    candidates = [os.path.join(root, "include", name)]
    if kind == '"':
        candidates.insert(0, os.path.join(os.path.dirname(here), name))
    for c in candidates:
        if os.path.exists(c):
            return os.path.normpath(c)
    return None

def check(path, chain, seen, bad):
    if path in seen:
        return
    seen.add(path)
    for kind, name in includes(path):
        if torch_re.match(name):
            bad.append(" -> ".join(os.path.relpath(p, root) for p in chain + [path]) + f" includes <{name}>")
            continue
        target = resolve(kind, name, path)
        if target:
            check(target, chain + [path], seen, bad)

core = []
for d, _, files in os.walk(os.path.join(root, "lib")):
    for f in files:
        p = os.path.normpath(os.path.join(d, f))
        if f.endswith(".cpp") and p not in torch_sources and not p.startswith(os.path.join(root, "lib", "nn") + os.sep):
            core.append(p)
bad, seen = [], set()
for p in sorted(core):
    check(p, [], seen, bad)
for b in bad:
    print(b)
print(f"{len(core)} core sources, {len(seen)} files reached, {len(bad)} LibTorch includes")
sys.exit(1 if bad or len(core) < 20 else 0)
