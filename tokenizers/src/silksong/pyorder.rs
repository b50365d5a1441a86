//! The iteration orders of CPython 3.11 sets and of the networkx 3.6.1 routines that Mesh
//! Silksong's non-manifold splitting calls, reproduced so that the split is the reference's.
//!
//! Where the reference's result depends on an order, the order comes from one of these:
//! * **CPython `set` layout.** A set of ints (or of int tuples) iterates in hash-table slot order.
//!   [`PySet`] replays CPython 3.11's `setobject.c` insertion exactly: 8 slots to start, slot
//!   `hash & mask`, 9 linear probes then `i = 5i + 1 + perturb` (perturb shifted right by 5 each
//!   round), a resize to the next power of two above `4 × used` once `fill × 5 ≥ mask × 3`, and
//!   the re-insertion of the old slots in slot order. `hash(int) = int` for the small
//!   non-negative ids used here; tuples use CPython's xxHash-based `tuplehash` ([`tuple_hash`]).
//!   Only insertions are replayed: the reference never iterates a set it removed from.
//! * **dict insertion order** for graph nodes and adjacency (Python dicts keep insertion order;
//!   deleting keeps the order of the rest): [`PyGraph`] / [`PyDiGraph`] keep ordered vectors.
//! * **networkx subgraph views** iterate their nodes in the order of the *filter set* (a fresh
//!   `set` built from the given nodes) when `2 × |filter| < |graph|`, else in graph order
//!   (`FilterAtlas.__iter__`); neighbours always in the graph's adjacency order.
//!
//! Checked against CPython/networkx on generated cases in `tests` below (expected orders were
//! produced with Python 3.11.7 and networkx 3.6.1, the reference's versions).

/// CPython's `tuplehash` (3.8+) for a tuple of non-negative ints below 2^61 − 1.
pub fn tuple_hash(items: &[u64]) -> u64 {
    const P1: u64 = 11400714785074694791;
    const P2: u64 = 14029467366897019727;
    const P5: u64 = 2870177450012600261;
    let mut acc = P5;
    for &lane in items {
        acc = acc.wrapping_add(lane.wrapping_mul(P2));
        acc = acc.rotate_left(31);
        acc = acc.wrapping_mul(P1);
    }
    acc = acc.wrapping_add((items.len() as u64) ^ (P5 ^ 3527539));
    if acc == u64::MAX {
        return 1546275796;
    }
    acc
}

/// Insertion-only replay of a CPython 3.11 `set` (module docs). `K` is the key, `hash` its
/// CPython hash as `size_t`.
#[derive(Clone, Debug)]
pub struct PySet<K: Copy + PartialEq> {
    table: Vec<Option<(u64, K)>>,
    fill: usize,
}

impl<K: Copy + PartialEq> Default for PySet<K> {
    fn default() -> Self {
        PySet {
            table: vec![None; 8],
            fill: 0,
        }
    }
}

const LINEAR_PROBES: usize = 9;

impl<K: Copy + PartialEq> PySet<K> {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn len(&self) -> usize {
        self.fill
    }
    pub fn is_empty(&self) -> bool {
        self.fill == 0
    }
    pub fn contains(&self, key: K) -> bool {
        self.table
            .iter()
            .any(|e| matches!(e, Some((_, k)) if *k == key))
    }
    /// `set.add` (set_add_entry).
    pub fn add(&mut self, hash: u64, key: K) {
        let mask = self.table.len() - 1;
        let mut i = (hash as usize) & mask;
        let mut perturb = hash;
        loop {
            let probes = if i + LINEAR_PROBES <= mask {
                LINEAR_PROBES
            } else {
                0
            };
            for j in i..=i + probes {
                match self.table[j] {
                    None => {
                        self.table[j] = Some((hash, key));
                        self.fill += 1;
                        if self.fill * 5 >= mask * 3 {
                            self.resize(self.fill * 4);
                        }
                        return;
                    }
                    Some((h, k)) if h == hash && k == key => return,
                    _ => {}
                }
            }
            perturb >>= 5;
            i = (i
                .wrapping_mul(5)
                .wrapping_add(1)
                .wrapping_add(perturb as usize))
                & mask;
        }
    }
    fn resize(&mut self, minused: usize) {
        let mut size = 8usize;
        while size <= minused {
            size <<= 1;
        }
        let old = std::mem::replace(&mut self.table, vec![None; size]);
        let mask = size - 1;
        for (hash, key) in old.into_iter().flatten() {
            // set_insert_clean
            let mut i = (hash as usize) & mask;
            let mut perturb = hash;
            'probe: loop {
                if self.table[i].is_none() {
                    self.table[i] = Some((hash, key));
                    break 'probe;
                }
                if i + LINEAR_PROBES <= mask {
                    for j in 1..=LINEAR_PROBES {
                        if self.table[i + j].is_none() {
                            self.table[i + j] = Some((hash, key));
                            break 'probe;
                        }
                    }
                }
                perturb >>= 5;
                i = (i
                    .wrapping_mul(5)
                    .wrapping_add(1)
                    .wrapping_add(perturb as usize))
                    & mask;
            }
        }
    }
    /// Keys in CPython iteration order.
    pub fn order(&self) -> Vec<K> {
        self.table.iter().flatten().map(|&(_, k)| k).collect()
    }
}

/// A set of node ids (`hash(i) = i`).
pub type IntSet = PySet<u32>;

impl IntSet {
    pub fn insert(&mut self, v: u32) {
        self.add(u64::from(v), v);
    }
    /// `set(iterable)` of ints, in the iterable's order.
    pub fn from_ints(items: impl IntoIterator<Item = u32>) -> IntSet {
        let mut s = IntSet::new();
        for v in items {
            s.insert(v);
        }
        s
    }
}

/// `list(set(items))` for ints.
pub fn set_order_ints(items: impl IntoIterator<Item = u32>) -> Vec<u32> {
    IntSet::from_ints(items).order()
}

/// `list(set(items))` for 2-tuples of ints.
pub fn set_order_pairs(items: impl IntoIterator<Item = (u32, u32)>) -> Vec<(u32, u32)> {
    let mut s: PySet<(u32, u32)> = PySet::new();
    for (a, b) in items {
        s.add(tuple_hash(&[u64::from(a), u64::from(b)]), (a, b));
    }
    s.order()
}

/// An undirected `nx.Graph` with dict-ordered nodes and adjacency.
#[derive(Clone, Debug, Default)]
pub struct PyGraph {
    pub nodes: Vec<u32>,
    adj: Vec<(u32, Vec<u32>)>,
}

impl PyGraph {
    /// `G = nx.Graph(); G.add_edges_from(edges)`.
    pub fn from_edges(edges: &[(u32, u32)]) -> PyGraph {
        let mut g = PyGraph::default();
        for &(u, v) in edges {
            g.add_edge(u, v);
        }
        g
    }
    fn slot(&self, n: u32) -> Option<usize> {
        self.adj.iter().position(|(k, _)| *k == n)
    }
    pub fn has_node(&self, n: u32) -> bool {
        self.slot(n).is_some()
    }
    /// Adds `n` if new; its slot either way (so an edge costs one search per end, not two).
    fn add_node(&mut self, n: u32) -> usize {
        self.slot(n).unwrap_or_else(|| {
            self.nodes.push(n);
            self.adj.push((n, Vec::new()));
            self.adj.len() - 1
        })
    }
    pub fn add_edge(&mut self, u: u32, v: u32) {
        let su = self.add_node(u);
        let sv = self.add_node(v);
        if !self.adj[su].1.contains(&v) {
            self.adj[su].1.push(v);
        }
        if !self.adj[sv].1.contains(&u) {
            self.adj[sv].1.push(u);
        }
    }
    /// Neighbours in adjacency (insertion) order.
    pub fn neighbors(&self, n: u32) -> &[u32] {
        &self.adj[self.slot(n).expect("node in graph")].1
    }
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    /// `G.remove_nodes_from(nodes)`.
    pub fn remove_nodes(&mut self, nodes: &[u32]) {
        for &n in nodes {
            if let Some(s) = self.slot(n) {
                let nbrs = self.adj.remove(s).1;
                self.nodes.retain(|&x| x != n);
                for u in nbrs {
                    if let Some(su) = self.slot(u) {
                        self.adj[su].1.retain(|&x| x != n);
                    }
                }
            }
        }
    }
    /// `G.copy()`: nodes in order, then edges re-added `for u in nodes for v in adj[u]`, which
    /// can reorder adjacency lists.
    pub fn py_copy(&self) -> PyGraph {
        let mut g = PyGraph::default();
        for &n in &self.nodes {
            g.add_node(n);
        }
        for (u, nbrs) in &self.adj {
            for &v in nbrs {
                g.add_edge(*u, v);
            }
        }
        g
    }
    /// `nx.connected_components(G)`: components in the order of their first node, each as the
    /// set `_plain_bfs` builds (`{source}` then `add` in BFS order).
    pub fn connected_components(&self) -> Vec<IntSet> {
        let mut seen = mesh::fasthash::FastSet::default();
        let mut out = Vec::new();
        for &v in &self.nodes {
            if seen.contains(&v) {
                continue;
            }
            let mut comp = IntSet::new();
            comp.insert(v);
            let mut members = vec![v];
            let mut next = vec![v];
            while !next.is_empty() {
                let this = std::mem::take(&mut next);
                for x in this {
                    for &w in self.neighbors(x) {
                        if !members.contains(&w) {
                            comp.insert(w);
                            members.push(w);
                            next.push(w);
                        }
                    }
                }
            }
            seen.extend(members);
            out.push(comp);
        }
        out
    }
    /// `G.edges(nbunch)` as `(n, nbr)` pairs, nbunch in the given order.
    pub fn edges_of(&self, nbunch: &[u32]) -> Vec<(u32, u32)> {
        let mut seen: Vec<u32> = Vec::new();
        let mut out = Vec::new();
        for &n in nbunch {
            if !self.has_node(n) {
                continue;
            }
            for &nbr in self.neighbors(n) {
                if !seen.contains(&nbr) {
                    out.push((n, nbr));
                }
            }
            seen.push(n);
        }
        out
    }
    /// Node iteration order of the view `G.subgraph(nodes)` where `nodes` iterates in the given
    /// order (module docs).
    pub fn subgraph_order(&self, nodes: &[u32]) -> Vec<u32> {
        let filter = IntSet::from_ints(nodes.iter().copied().filter(|&n| self.has_node(n)));
        view_order(&filter, &self.nodes)
    }
}

/// `FilterAtlas.__iter__`: the filter set's order when `2·|filter| < |atlas|`, else atlas order.
fn view_order(filter: &IntSet, atlas: &[u32]) -> Vec<u32> {
    if 2 * filter.len() < atlas.len() {
        filter
            .order()
            .into_iter()
            .filter(|n| atlas.contains(n))
            .collect()
    } else {
        let members = filter.order();
        atlas
            .iter()
            .copied()
            .filter(|n| members.contains(n))
            .collect()
    }
}

/// A graph restricted to `order` (a subgraph view, its node order already resolved).
pub struct View<'a> {
    pub graph: &'a PyGraph,
    pub order: Vec<u32>,
}

impl View<'_> {
    /// `n`'s neighbours in the view, in adjacency order (an iterator: a `Vec` per call was an
    /// allocation per node visit of every search below).
    pub fn neighbors(&self, n: u32) -> impl Iterator<Item = u32> + '_ {
        self.graph
            .neighbors(n)
            .iter()
            .copied()
            .filter(|x| self.order.contains(x))
    }
    pub fn edge_count(&self) -> usize {
        self.order
            .iter()
            .map(|&n| self.neighbors(n).count())
            .sum::<usize>()
            / 2
    }
    /// `nx.is_tree` of a connected view.
    pub fn is_tree(&self) -> bool {
        self.order.len() == self.edge_count() + 1
    }
    /// The first of the longest of [`View::dijkstra_paths`]`(source)` (the paths are listed in
    /// the order nodes are found): the path to the first node found at the greatest depth, read
    /// back through BFS parents, instead of every path as a copy of its parent's.
    pub fn first_longest_path(&self, source: u32) -> Vec<u32> {
        const ROOT: usize = usize::MAX;
        // (node, index of its BFS parent here, depth), in the order found
        let mut found: Vec<(u32, usize, usize)> = vec![(source, ROOT, 0)];
        let mut deepest = 0;
        let mut head = 0;
        while head < found.len() {
            let (v, _, depth) = found[head];
            for u in self.neighbors(v) {
                if !found.iter().any(|e| e.0 == u) {
                    found.push((u, head, depth + 1));
                    if depth + 1 > found[deepest].2 {
                        deepest = found.len() - 1;
                    }
                }
            }
            head += 1;
        }
        let mut path = Vec::with_capacity(found[deepest].2 + 1);
        let mut k = deepest;
        while k != ROOT {
            path.push(found[k].0);
            k = found[k].1;
        }
        path.reverse();
        path
    }
    /// `nx.single_source_dijkstra_path(view, source).values()` with unit weights: the BFS tree
    /// paths in the order nodes are finalised. (The splitting reads only
    /// [`View::first_longest_path`]; this is its reference in the tests.)
    #[cfg(test)]
    pub fn dijkstra_paths(&self, source: u32) -> Vec<Vec<u32>> {
        let mut paths: Vec<(u32, Vec<u32>)> = vec![(source, vec![source])];
        let mut head = 0;
        while head < paths.len() {
            let (v, p) = paths[head].clone();
            head += 1;
            for u in self.neighbors(v) {
                if !paths.iter().any(|(k, _)| *k == u) {
                    let mut q = p.clone();
                    q.push(u);
                    paths.push((u, q));
                }
            }
        }
        paths.into_iter().map(|(_, p)| p).collect()
    }
    /// `nx.simple_cycles(view.to_directed())` (networkx 3.6.1: SCC split, Johnson's search from
    /// the first node of each strongly connected component in set order).
    pub fn simple_cycles(&self) -> Vec<Vec<u32>> {
        // to_directed(): nodes in view order, succ in filtered adjacency order; then
        // simple_cycles rebuilds `DiGraph((u, v) for u in G for v in G[u])`.
        let mut dg = PyDiGraph::default();
        for &u in &self.order {
            for v in self.neighbors(u) {
                dg.add_edge(u, v);
            }
        }
        let mut cycles = Vec::new();
        let all: Vec<u32> = dg.nodes.clone();
        let mut components: Vec<IntSet> =
            dg.scc(&all).into_iter().filter(|c| c.len() >= 2).collect();
        while let Some(c) = components.pop() {
            // Gc = G.subgraph(c): filter set rebuilt from c's iteration order.
            let filter = IntSet::from_ints(c.order().into_iter().filter(|n| dg.nodes.contains(n)));
            let v = c.order()[0];
            dg.johnson(&filter, v, &mut cycles);
            dg.remove_node(v);
            let gc_order = view_order(&filter, &dg.nodes);
            components.extend(dg.scc(&gc_order).into_iter().filter(|c| c.len() >= 2));
        }
        cycles
    }
}

/// A `nx.DiGraph` with dict-ordered nodes and successors.
#[derive(Clone, Debug, Default)]
pub struct PyDiGraph {
    pub nodes: Vec<u32>,
    succ: Vec<(u32, Vec<u32>)>,
}

impl PyDiGraph {
    fn slot(&self, n: u32) -> Option<usize> {
        self.succ.iter().position(|(k, _)| *k == n)
    }
    fn add_edge(&mut self, u: u32, v: u32) {
        for n in [u, v] {
            if self.slot(n).is_none() {
                self.nodes.push(n);
                self.succ.push((n, Vec::new()));
            }
        }
        let s = self.slot(u).unwrap();
        if !self.succ[s].1.contains(&v) {
            self.succ[s].1.push(v);
        }
    }
    fn remove_node(&mut self, v: u32) {
        if let Some(s) = self.slot(v) {
            self.succ.remove(s);
            self.nodes.retain(|&x| x != v);
            for (_, l) in &mut self.succ {
                l.retain(|&x| x != v);
            }
        }
    }
    /// The view of `members` in local indices: `succ[i]` lists the successors of `members[i]`
    /// that are members (in successor order), as indices into `members`.
    fn local_view(&self, members: &[u32]) -> Vec<Vec<usize>> {
        let mut sorted: Vec<(u32, usize)> = members.iter().enumerate().map(|(i, &v)| (v, i)).collect();
        sorted.sort_unstable();
        let index = |v: u32| sorted.binary_search_by_key(&v, |e| e.0).ok().map(|k| sorted[k].1);
        members
            .iter()
            .map(|&v| self.succ[self.slot(v).unwrap()].1.iter().filter_map(|&w| index(w)).collect())
            .collect()
    }
    /// `nx.strongly_connected_components` over the (view) nodes `order` (Tarjan, iterative, as
    /// networkx writes it); each component as the set it builds. Worked in local indices.
    fn scc(&self, order: &[u32]) -> Vec<IntSet> {
        const NONE: usize = usize::MAX;
        let n = order.len();
        let succ = self.local_view(order);
        let mut preorder = vec![NONE; n];
        let mut lowlink = vec![NONE; n];
        let mut found = vec![false; n];
        let mut scc_queue: Vec<usize> = Vec::new();
        let mut counter = 0usize;
        let mut next = vec![0usize; n];
        let mut out = Vec::new();
        for source in 0..n {
            if found[source] {
                continue;
            }
            let mut queue = vec![source];
            while let Some(&v) = queue.last() {
                if preorder[v] == NONE {
                    counter += 1;
                    preorder[v] = counter;
                }
                let mut done = true;
                while next[v] < succ[v].len() {
                    let w = succ[v][next[v]];
                    next[v] += 1;
                    if preorder[w] == NONE {
                        queue.push(w);
                        done = false;
                        break;
                    }
                }
                if done {
                    let pv = preorder[v];
                    let mut low = pv;
                    for &w in &succ[v] {
                        if !found[w] {
                            let pw = preorder[w];
                            if pw > pv {
                                low = low.min(lowlink[w]);
                            } else {
                                low = low.min(pw);
                            }
                        }
                    }
                    lowlink[v] = low;
                    queue.pop();
                    if low == pv {
                        let mut comp = IntSet::new();
                        comp.insert(order[v]);
                        found[v] = true;
                        while let Some(&k) = scc_queue.last() {
                            if preorder[k] > pv {
                                scc_queue.pop();
                                comp.insert(order[k]);
                                found[k] = true;
                            } else {
                                break;
                            }
                        }
                        out.push(comp);
                    } else {
                        scc_queue.push(v);
                    }
                }
            }
        }
        out
    }
    /// `_johnson_cycle_search(G.subgraph(filter), [start])`, appending every cycle found. Worked
    /// in local indices (the view does not change during the search).
    fn johnson(&self, filter: &IntSet, start: u32, cycles: &mut Vec<Vec<u32>>) {
        let members: Vec<u32> = filter
            .order()
            .into_iter()
            .filter(|n| self.nodes.contains(n))
            .collect();
        let succ = self.local_view(&members);
        let n = members.len();
        let s = members.iter().position(|&m| m == start).expect("start in the view");
        let mut path = vec![s];
        let mut blocked = vec![false; n];
        blocked[s] = true;
        // B[w] in insertion order (a set: no repeats).
        let mut b: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut stack: Vec<(usize, usize)> = vec![(s, 0)];
        let mut closed = vec![false];
        while !stack.is_empty() {
            let top = stack.len() - 1;
            let mut descended = false;
            let node = stack[top].0;
            while stack[top].1 < succ[node].len() {
                let w = succ[node][stack[top].1];
                stack[top].1 += 1;
                if w == s {
                    cycles.push(path.iter().map(|&i| members[i]).collect());
                    *closed.last_mut().unwrap() = true;
                } else if !blocked[w] {
                    path.push(w);
                    closed.push(false);
                    stack.push((w, 0));
                    blocked[w] = true;
                    descended = true;
                    break;
                }
            }
            if descended {
                continue;
            }
            stack.pop();
            let v = path.pop().unwrap();
            if closed.pop().unwrap() {
                if let Some(last) = closed.last_mut() {
                    *last = true;
                }
                let mut unblock = vec![v];
                while let Some(u) = unblock.pop() {
                    if blocked[u] {
                        blocked[u] = false;
                        unblock.extend(std::mem::take(&mut b[u]));
                    }
                }
            } else {
                for &w in &succ[v] {
                    if !b[w].contains(&v) {
                        b[w].push(v);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tuple_hash_matches_cpython() {
        // python3.11 -c "print(hash((1,2)), hash((5,3)), hash((0,1)))"
        assert_eq!(tuple_hash(&[1, 2]) as i64, -3550055125485641917);
        assert_eq!(tuple_hash(&[5, 3]) as i64, 669240982178544184);
        assert_eq!(tuple_hash(&[0, 1]) as i64, -1950498447580522560);
    }

    fn ints(v: &serde_json::Value) -> Vec<u32> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap() as u32)
            .collect()
    }

    #[test]
    fn orders_match_cpython_and_networkx_vectors() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/silksong_pyorder.json"
        );
        let data: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        for case in data["sets"].as_array().unwrap() {
            assert_eq!(
                set_order_ints(ints(&case["items"])),
                ints(&case["order"]),
                "{case}"
            );
        }
        for case in data["pair_sets"].as_array().unwrap() {
            let pairs = |v: &serde_json::Value| -> Vec<(u32, u32)> {
                v.as_array()
                    .unwrap()
                    .iter()
                    .map(|p| {
                        let p = ints(p);
                        (p[0], p[1])
                    })
                    .collect()
            };
            assert_eq!(
                set_order_pairs(pairs(&case["items"])),
                pairs(&case["order"])
            );
        }
        let mut cycles_checked = 0;
        for (gi, case) in data["graphs"].as_array().unwrap().iter().enumerate() {
            let edges: Vec<(u32, u32)> = case["edges"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    let p = ints(p);
                    (p[0], p[1])
                })
                .collect();
            let g = PyGraph::from_edges(&edges);
            let comps = g.connected_components();
            let want: Vec<Vec<u32>> = case["components"]
                .as_array()
                .unwrap()
                .iter()
                .map(ints)
                .collect();
            assert_eq!(
                comps.iter().map(|c| c.order()).collect::<Vec<_>>(),
                want,
                "graph {gi} components"
            );
            for (ci, c) in comps.iter().enumerate() {
                let eo: Vec<Vec<u32>> = case["edges_of"][ci]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(ints)
                    .collect();
                let got: Vec<Vec<u32>> = g
                    .edges_of(&c.order())
                    .into_iter()
                    .map(|(a, b)| vec![a, b])
                    .collect();
                assert_eq!(got, eo, "graph {gi} edges_of {ci}");
                let vw = &case["views"][ci];
                let view = View {
                    graph: &g,
                    order: g.subgraph_order(&c.order()),
                };
                assert_eq!(view.order, ints(&vw["order"]), "graph {gi} view order {ci}");
                assert_eq!(view.is_tree(), vw["is_tree"].as_bool().unwrap());
                if let Some(cy) = vw.get("cycles") {
                    let want: Vec<Vec<u32>> = cy.as_array().unwrap().iter().map(ints).collect();
                    assert_eq!(view.simple_cycles(), want, "graph {gi} cycles {ci}");
                    cycles_checked += 1;
                }
                for (si, &s) in view.order.iter().enumerate() {
                    let want: Vec<Vec<u32>> = vw["paths"][si]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(ints)
                        .collect();
                    assert_eq!(view.dijkstra_paths(s), want, "graph {gi} paths from {s}");
                    let first_longest = want.iter().fold(Vec::new(), |best, p| if p.len() > best.len() { p.clone() } else { best });
                    assert_eq!(view.first_longest_path(s), first_longest, "graph {gi} longest path from {s}");
                }
            }
            let cp = g.py_copy();
            for row in case["copy_adj"].as_array().unwrap() {
                let n = row[0].as_u64().unwrap() as u32;
                assert_eq!(
                    cp.neighbors(n),
                    ints(&row[1]).as_slice(),
                    "graph {gi} copy adj {n}"
                );
            }
            if let Some(ar) = case.get("after_remove") {
                let mut g2 = g.clone();
                g2.remove_nodes(&ints(&ar["removed"]));
                let comps = g2.connected_components();
                let want: Vec<Vec<u32>> = ar["components"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(ints)
                    .collect();
                assert_eq!(comps.iter().map(|c| c.order()).collect::<Vec<_>>(), want);
                let orders: Vec<Vec<u32>> =
                    ar["orders"].as_array().unwrap().iter().map(ints).collect();
                let got: Vec<Vec<u32>> = comps
                    .iter()
                    .map(|c| g2.subgraph_order(&c.order()))
                    .collect();
                assert_eq!(got, orders, "graph {gi} orders after removal");
            }
        }
        assert!(cycles_checked > 50);
    }
}
