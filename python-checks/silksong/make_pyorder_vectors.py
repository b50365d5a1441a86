"""Test vectors for meshbench's replay of CPython set order and networkx 3.6.1 iteration orders
(tokenizers/src/silksong/pyorder.rs). Run with Python 3.11 + networkx 3.6.1 (Silksong's pins):

    python python-checks/silksong/make_pyorder_vectors.py > tokenizers/tests/data/silksong_pyorder.json
"""
import json
import random
import sys

import networkx as nx

rng = random.Random(12)
out = {"python": sys.version.split()[0], "networkx": nx.__version__, "sets": [], "pair_sets": [], "graphs": []}
for _ in range(200):
    n = rng.randint(1, 60)
    hi = rng.choice([10, 100, 5000])
    items = [rng.randrange(hi) for _ in range(n)]
    out["sets"].append({"items": items, "order": list(set(items))})
for _ in range(100):
    n = rng.randint(1, 30)
    items = [tuple(sorted((rng.randrange(3000), rng.randrange(3000)))) for _ in range(n)]
    out["pair_sets"].append({"items": items, "order": [list(t) for t in set(items)]})
for _ in range(300):
    k = rng.randint(2, 9)
    base = rng.randrange(4000)
    pool = [base + rng.randrange(200) if rng.random() < 0.7 else rng.randrange(4000) for _ in range(k)]
    pool = list(dict.fromkeys(pool))
    m = rng.randint(1, 2 * len(pool))
    edges = []
    for _ in range(m):
        a, b = rng.sample(pool, 2) if len(pool) > 1 else (pool[0], pool[0] + 1)
        edges.append((min(a, b), max(a, b)))
    edges = list(dict.fromkeys(edges))
    G = nx.Graph()
    G.add_edges_from(edges)
    comps = list(nx.connected_components(G))
    rec = {"edges": edges, "components": [list(c) for c in comps], "edges_of": [], "views": []}
    for c in comps:
        rec["edges_of"].append([list(e) for e in G.edges(c)])
        sub = G.subgraph(c)
        v = {"order": list(sub.nodes()), "is_tree": nx.is_tree(sub)}
        if not v["is_tree"]:
            v["cycles"] = list(nx.simple_cycles(sub.to_directed()))
        v["paths"] = [list(nx.single_source_dijkstra_path(sub, s).values()) for s in sub.nodes()]
        rec["views"].append(v)
    cp = G.copy()
    rec["copy_adj"] = [[n, list(cp.adj[n])] for n in cp.nodes()]
    if len(comps[0]) > 2:
        drop = list(comps[0])[:1]
        G.remove_nodes_from(drop)
        rec["after_remove"] = {"removed": drop, "components": [list(c) for c in nx.connected_components(G)],
                               "orders": [list(G.subgraph(c).nodes()) for c in nx.connected_components(G)]}
    out["graphs"].append(rec)
json.dump(out, sys.stdout)
