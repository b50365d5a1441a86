//! Mesh Silksong's non-manifold splitting (`silkutils/meshdata/mesh_structure.py`:
//! `pre_process_NM`, `first_process_NM`, `post_process_NM` and their helpers), reproduced step
//! for step, including its iteration orders (see [`super::pyorder`]).
//!
//! Per vertex the "link graph" has one node per opposite-edge endpoint and one edge per incident
//! face (`nx.Graph` built from the dict of opposite edges, in face order).
//! * pre: a vertex whose link has ≥ 2 connected components gets a copy per extra component
//!   (networkx component order; the faces of a component are listed by `G.edges(component_set)`,
//!   i.e. in the component *set's* CPython order). The per-vertex dicts are built once, before
//!   any split, exactly as the reference does (so later vertices see the ids of the input).
//! * first: every vertex whose link is not one simple cycle or path is split into groups: longest
//!   simple cycle (2-cycles skipped; with several, the one touching the fewest existing face
//!   groups, then the longest), else the longest BFS path, repeatedly; leftover edges become
//!   singleton groups (their order is that of a CPython `set` of edge tuples). Processing order:
//!   first NM vertex with a cycle, then the most recently influenced neighbour (LIFO over
//!   `list(set(neighbours))`), else the next in the list. A union-find tracks face groups.
//! * post: the "pre" split again on the result, every link checked to be a chain or a cycle.
//!
//! Exceptions of the reference become `Err(reason)` with its message.

use super::pyorder::{set_order_ints, set_order_pairs, PyGraph, View};

/// The reference's `UnionFind` (union by rank, path compression; ties attach b under a).
#[derive(Clone, Debug, Default)]
pub struct UnionFind {
    pub parent: Vec<usize>,
    rank: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
            rank: vec![1; n],
        }
    }
    pub fn find(&mut self, a: usize) -> usize {
        if self.parent[a] != a {
            let r = self.find(self.parent[a]);
            self.parent[a] = r;
        }
        self.parent[a]
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            if self.rank[ra] > self.rank[rb] {
                self.parent[rb] = ra;
            } else if self.rank[ra] < self.rank[rb] {
                self.parent[ra] = rb;
            } else {
                self.parent[rb] = ra;
                self.rank[ra] += 1;
            }
        }
    }
    fn extend(&mut self) -> usize {
        let n = self.parent.len();
        self.parent.push(n);
        self.rank.push(1);
        n
    }
    fn group_num(&mut self, cc: &[usize]) -> usize {
        let roots: Vec<u32> = cc.iter().map(|&x| self.find(x) as u32).collect();
        set_order_ints(roots).len()
    }
    fn union_group(&mut self, cc: &[usize]) -> usize {
        for w in cc.windows(2) {
            self.union(w[0], w[1]);
        }
        self.find(cc[0])
    }
}

fn edge_key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// One entry `edge_key → face` of a vertex's opposite-edge dict.
type EdgeFace = ((u32, u32), usize);
/// An insertion-ordered dict `edge_key → face` (a vertex's opposite edges).
type EdgeFaces = Vec<EdgeFace>;

fn dict_set(d: &mut EdgeFaces, k: (u32, u32), f: usize) {
    match d.iter_mut().find(|(key, _)| *key == k) {
        Some(e) => e.1 = f,
        None => d.push((k, f)),
    }
}

fn dict_get(d: &[EdgeFace], k: (u32, u32)) -> usize {
    d.iter()
        .find(|(key, _)| *key == k)
        .map(|e| e.1)
        .expect("edge of the link graph")
}

/// Largest link handled by [`link_shape`] on the stack; larger links take the networkx path.
const LINK_MAX_NODES: usize = 64;

/// Scratch of [`link_shape`]: per vertex id, the stamp of the call that last gave it a slot and
/// that slot. A call takes a fresh stamp, so no entry needs clearing between calls.
#[derive(Clone, Debug, Default)]
struct NodeSlots {
    table: Vec<(u32, u32)>,
    stamp: u32,
}

impl NodeSlots {
    /// Room for the vertex ids below `n` (larger ids grow the table).
    fn with_vertices(n: usize) -> NodeSlots {
        NodeSlots { table: vec![(0, 0); n], stamp: 0 }
    }
    /// A stamp no entry holds (0 is never handed out: fresh entries are `(0, 0)`).
    fn next_stamp(&mut self) -> u32 {
        if self.stamp == u32::MAX {
            self.table.fill((0, 0));
            self.stamp = 0;
        }
        self.stamp += 1;
        self.stamp
    }
    fn entry(&mut self, x: u32) -> &mut (u32, u32) {
        let x = x as usize;
        if x >= self.table.len() {
            self.table.resize(x + 1, (0, 0));
        }
        &mut self.table[x]
    }
}

/// Whether the link graph `nx.Graph(d's edges)` is one simple cycle or path, without building it:
/// `Some(is_cycle)` when the link is one simple cycle or one simple path, with its nodes in the
/// graph's insertion order (each edge adds `a`, then `b`) appended to `nodes`. `None` for anything
/// else (a node of degree ≥ 3, several components, a self-loop, more than [`LINK_MAX_NODES`]
/// nodes), which the caller hands to the general code; `nodes` is unchanged then. `slots` maps
/// vertex ids to table slots (one scratch serves every call).
fn link_shape(d: &[EdgeFace], slots: &mut NodeSlots, nodes: &mut Vec<u32>) -> Option<bool> {
    // A link has at most two nodes per edge. Most have at most 8 edges (a vertex with up to 8
    // faces), whose tables fit in 16 slots: set up in a few stores, while the 64-slot tables
    // were a memset call per vertex.
    if d.len() <= 8 {
        link_shape_in::<16>(d, slots, nodes)
    } else {
        link_shape_in::<LINK_MAX_NODES>(d, slots, nodes)
    }
}

/// [`link_shape`] with tables of `N` nodes (`N` ≤ [`LINK_MAX_NODES`], which bounds the result).
fn link_shape_in<const N: usize>(d: &[EdgeFace], slots: &mut NodeSlots, out: &mut Vec<u32>) -> Option<bool> {
    let stamp = slots.next_stamp();
    // A node's slot is looked up by its vertex id (the linear search of the nodes met so far
    // was most of this function's work).
    link_shape_by::<N>(d, out, |x, nodes, n| {
        let e = slots.entry(x);
        if e.0 == stamp {
            return Some(e.1 as usize);
        }
        if *n == N {
            return None;
        }
        *e = (stamp, *n as u32);
        nodes[*n] = x;
        *n += 1;
        Some(*n - 1)
    })
}

/// The shape check of [`link_shape_in`], given how a vertex id finds its node slot: `slot(x,
/// nodes, n)` returns `x`'s slot among the `n` nodes met so far, adding `x` as node `n` when it is
/// new, or `None` when the `N` slots are full.
#[inline(always)]
fn link_shape_by<const N: usize>(
    d: &[EdgeFace],
    out: &mut Vec<u32>,
    mut slot: impl FnMut(u32, &mut [u32; N], &mut usize) -> Option<usize>,
) -> Option<bool> {
    let mut nodes = [0u32; N];
    let mut nbrs = [[0u8; 2]; N];
    let mut deg = [0u8; N];
    let mut n = 0usize;
    for &((a, b), _) in d {
        if a == b {
            return None;
        }
        let (i, j) = (slot(a, &mut nodes, &mut n)?, slot(b, &mut nodes, &mut n)?);
        // The dict's keys are distinct edges, so no edge repeats: every key adds one to each degree.
        for (p, q) in [(i, j), (j, i)] {
            if deg[p] == 2 {
                return None;
            }
            nbrs[p][deg[p] as usize] = q as u8;
            deg[p] += 1;
        }
    }
    if n < 2 {
        return None;
    }
    let end = (0..n).find(|&i| deg[i] == 1);
    // Walk from an end (or from any node of a cycle) and count the nodes reached.
    let start = end.unwrap_or(0);
    let (mut prev, mut cur, mut seen) = (usize::MAX, start, 1usize);
    loop {
        let next = nbrs[cur][..deg[cur] as usize].iter().map(|&x| x as usize).find(|&x| x != prev);
        match next {
            Some(x) if x == start => break,
            Some(x) => {
                prev = cur;
                cur = x;
                seen += 1;
                if seen > n {
                    return None;
                }
            }
            None => break,
        }
    }
    if seen != n {
        return None;
    }
    out.extend_from_slice(&nodes[..n]);
    Some(end.is_none())
}

#[cfg(test)]
/// [`link_shape`] as it was written first, finding each node's slot by a linear search of the
/// nodes met so far: the reference of [`link_shape`]'s tests (the rest of the check is shared,
/// [`link_shape_by`]).
fn link_shape_search(d: &[EdgeFace], nodes: &mut Vec<u32>) -> Option<bool> {
    if d.len() <= 8 {
        link_shape_search_in::<16>(d, nodes)
    } else {
        link_shape_search_in::<LINK_MAX_NODES>(d, nodes)
    }
}

#[cfg(test)]
/// [`link_shape_search`] with tables of `N` nodes.
fn link_shape_search_in<const N: usize>(d: &[EdgeFace], out: &mut Vec<u32>) -> Option<bool> {
    link_shape_by::<N>(d, out, |x, nodes, n| {
        if let Some(i) = nodes[..*n].iter().position(|&y| y == x) {
            return Some(i);
        }
        if *n == N {
            return None;
        }
        nodes[*n] = x;
        *n += 1;
        Some(*n - 1)
    })
}

/// What [`NmState::init_edge_graph`] reads of a connected link graph `nx.Graph(d's edges)`,
/// worked out from the dict's keys without building the graph: the keys are distinct edges
/// without self-loops (faces have distinct corners), so a node's degree is the number of keys
/// it is in, and the graph has one edge per key.
struct LinkFacts {
    /// The nodes in graph order (each edge adds `a`, then `b`).
    nodes: Vec<u32>,
    /// `nx.is_tree`: nodes = edges + 1.
    tree: bool,
    /// Some node has three or more neighbours.
    branching: bool,
}

impl LinkFacts {
    /// `None` when the link is not connected (or, never met, has a self-loop).
    fn of(d: &[EdgeFace]) -> Option<LinkFacts> {
        let mut nodes: Vec<u32> = Vec::with_capacity(2 * d.len());
        let mut deg: Vec<u32> = Vec::with_capacity(2 * d.len());
        // Union-find over node indices, for connectivity.
        let mut parent: Vec<usize> = Vec::with_capacity(2 * d.len());
        fn root(parent: &mut [usize], mut x: usize) -> usize {
            while parent[x] != x {
                parent[x] = parent[parent[x]];
                x = parent[x];
            }
            x
        }
        let index = |x: u32, nodes: &mut Vec<u32>, deg: &mut Vec<u32>, parent: &mut Vec<usize>| {
            let i = nodes.iter().position(|&y| y == x).unwrap_or_else(|| {
                nodes.push(x);
                deg.push(0);
                parent.push(parent.len());
                nodes.len() - 1
            });
            deg[i] += 1;
            i
        };
        let mut components = 0usize;
        for &((a, b), _) in d {
            if a == b {
                return None;
            }
            let before = nodes.len();
            let i = index(a, &mut nodes, &mut deg, &mut parent);
            let j = index(b, &mut nodes, &mut deg, &mut parent);
            components += nodes.len() - before;
            let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
            if ri != rj {
                parent[ri] = rj;
                components -= 1;
            }
        }
        if components != 1 {
            return None;
        }
        Some(LinkFacts {
            tree: nodes.len() == d.len() + 1,
            branching: deg.iter().any(|&k| k > 2),
            nodes,
        })
    }
}

/// What `first` records per vertex of its input for the pre-components, in two flat lists
/// (vertex `v`'s share is `list[start[v]..start[v + 1]]`; a `Vec` per vertex was two allocations
/// per vertex): the link's nodes in graph order (the reference's `neighbor_points`) and its pure
/// faces (`pure_faces`, only read for manifold vertices). Entries are closed in vertex order.
struct Links {
    points_start: Vec<u32>,
    points: Vec<u32>,
    pure_start: Vec<u32>,
    pure: Vec<usize>,
}

impl Links {
    fn with_vertices(n: usize) -> Links {
        let mut points_start = Vec::with_capacity(n + 1);
        points_start.push(0);
        let mut pure_start = Vec::with_capacity(n + 1);
        pure_start.push(0);
        Links { points_start, points: Vec::with_capacity(6 * n), pure_start, pure: Vec::with_capacity(6 * n) }
    }
    /// Ends the current vertex's entry (what was appended since the last close is its share).
    fn close(&mut self) {
        self.points_start.push(self.points.len() as u32);
        self.pure_start.push(self.pure.len() as u32);
    }
    fn points(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.points[self.points_start[v] as usize..self.points_start[v + 1] as usize]
    }
    fn pure(&self, v: u32) -> &[usize] {
        let v = v as usize;
        &self.pure[self.pure_start[v] as usize..self.pure_start[v + 1] as usize]
    }
}

/// The per-vertex opposite-edge dicts of the triangles at one moment ([`NmState::face_groups`])
/// with each dict's [`link_shape`] nodes. All three passes read these dicts: `pre` and `post`
/// build them from the triangles, `first` from its per-vertex face lists. A split changes the
/// dicts of few vertices only ([`NmState::touched`]: the split vertex, its copies and the corners
/// of the faces moved to a copy; no other face changes), so the dicts made for `pre` serve the
/// later passes for every vertex no pass touched, and only the touched ones are built again:
/// * `first`: an untouched vertex's face list is its faces in face order (only split vertices and
///   copies get another list from `pre`), and its faces are those of `pre`'s triangles, so its
///   dict is `pre`'s.
/// * `post`: it builds from the triangles after `first`, which are `pre`'s for every face around
///   a vertex neither pass touched; [`LinkDicts::refresh`] rebuilds the others.
///
/// One build and one shape check per vertex instead of three (the checks were a fifth of the
/// splitting's work).
struct LinkDicts {
    /// Per vertex: where its dict is in `entries` (a refreshed vertex's dict is appended).
    range: Vec<(usize, usize)>,
    entries: Vec<EdgeFace>,
    /// Per vertex: where its link's nodes are in `nodes` and how many, when the link is one
    /// simple cycle or path (`link_shape` is `Some`).
    shape: Vec<Option<(u32, u8)>>,
    nodes: Vec<u32>,
    slots: NodeSlots,
}

impl LinkDicts {
    fn of(start: Vec<usize>, entries: Vec<EdgeFace>) -> LinkDicts {
        let n = start.len() - 1;
        let mut shape = Vec::with_capacity(n);
        let mut nodes = Vec::new();
        let mut slots = NodeSlots::with_vertices(n);
        for v in 0..n {
            let d = &entries[start[v]..start[v + 1]];
            shape.push(Self::shape_of(d, &mut slots, &mut nodes));
        }
        let range = start.windows(2).map(|w| (w[0], w[1])).collect();
        LinkDicts { range, entries, shape, nodes, slots }
    }
    /// [`link_shape`] of `d` as stored in `shape` (its nodes appended to `nodes`).
    fn shape_of(d: &[EdgeFace], slots: &mut NodeSlots, nodes: &mut Vec<u32>) -> Option<(u32, u8)> {
        // Empty dicts are skipped by every pass; no shape needed.
        let at = nodes.len();
        let simple = !d.is_empty() && link_shape(d, slots, nodes).is_some();
        simple.then(|| (at as u32, (nodes.len() - at) as u8))
    }
    /// Builds again the dicts of the vertices marked in `touched` (one entry per vertex now, so
    /// copies made since are added), from `triangles` as [`NmState::face_groups`] does; the other
    /// vertices keep theirs.
    fn refresh(&mut self, triangles: &[[u32; 3]], touched: &[bool]) {
        let n = touched.len();
        self.range.resize(n, (0, 0));
        self.shape.resize(n, None);
        // (vertex, key, face) of the touched vertices, in face order, then grouped by vertex (a
        // stable sort keeps the face order within each).
        let mut items: Vec<(u32, (u32, u32), usize)> = Vec::new();
        for (fi, f) in triangles.iter().enumerate() {
            for (x, key) in [(f[0], edge_key(f[1], f[2])), (f[1], edge_key(f[2], f[0])), (f[2], edge_key(f[0], f[1]))] {
                if touched[x as usize] {
                    items.push((x, key, fi));
                }
            }
        }
        items.sort_by_key(|e| e.0);
        // A touched vertex may have no faces left: its dict is empty then.
        for v in (0..n).filter(|&v| touched[v]) {
            self.range[v] = (0, 0);
            self.shape[v] = None;
        }
        for group in items.chunk_by(|a, b| a.0 == b.0) {
            let v = group[0].0 as usize;
            let at = self.entries.len();
            for &(_, key, fi) in group {
                match self.entries[at..].iter_mut().find(|e| e.0 == key) {
                    Some(e) => e.1 = fi,
                    None => self.entries.push((key, fi)),
                }
            }
            self.range[v] = (at, self.entries.len());
            self.shape[v] = Self::shape_of(&self.entries[at..], &mut self.slots, &mut self.nodes);
        }
    }
    fn vertices(&self) -> usize {
        self.range.len()
    }
    fn dict(&self, v: usize) -> &[EdgeFace] {
        let (a, b) = self.range[v];
        &self.entries[a..b]
    }
    /// The link's nodes in graph order when it is one simple cycle or path.
    fn shape(&self, v: usize) -> Option<&[u32]> {
        self.shape[v].map(|(at, k)| &self.nodes[at as usize..at as usize + k as usize])
    }
}

/// State and counters of the non-manifold processing.
#[derive(Clone, Debug, Default)]
pub struct NmState {
    /// Vertex coordinates; copies are appended.
    pub coords: Vec<[u32; 3]>,
    /// Which original vertex each entry copies (itself for originals).
    pub copy_of: Vec<u32>,
    neighbor_faces: Vec<Vec<usize>>,
    nm_vert: Vec<Option<bool>>,
    pre_cc: Vec<Option<usize>>,
    nm_processed: Vec<bool>,
    /// Vertices whose opposite-edge dict a split changed ([`LinkDicts`]).
    touched: Vec<bool>,
    pub uf: UnionFind,
    pub triangle_cc: Vec<i64>,
    pub non_manifold_vertex_cnt: usize,
    pub non_manifold_born_vert_num: usize,
    pub max_edge_num: usize,
    pub non_manifold: bool,
}

/// Limits of the reference (`structure_limit` defaults of `Engine_SilkSong`).
pub const NM_MAX_EDGE_GRAPH: usize = 50;
pub const NM_MAX_NONMANI_VERTS: usize = 300;

impl NmState {
    pub fn new(coords: Vec<[u32; 3]>) -> Self {
        let n = coords.len();
        NmState {
            copy_of: (0..n as u32).collect(),
            coords,
            neighbor_faces: vec![Vec::new(); n],
            nm_vert: vec![None; n],
            pre_cc: vec![None; n],
            nm_processed: vec![false; n],
            touched: vec![false; n],
            ..NmState::default()
        }
    }

    fn push_copy(&mut self, of: usize, neighbor_faces: Vec<usize>) -> u32 {
        let id = self.coords.len() as u32;
        self.coords.push(self.coords[of]);
        self.copy_of.push(self.copy_of[of]);
        self.neighbor_faces.push(neighbor_faces);
        self.nm_vert.push(None);
        self.pre_cc.push(None);
        self.nm_processed.push(false);
        self.touched.push(true);
        self.non_manifold_born_vert_num += 1;
        id
    }

    /// Runs pre, first and post processing on `triangles` (modified in place).
    pub fn run(&mut self, triangles: &mut [[u32; 3]]) -> Result<(), String> {
        self.run_with(triangles, true)
    }

    /// [`Self::run`]; `reuse` false builds every pass's dicts from scratch (the simple path the
    /// tests compare [`LinkDicts`] reuse with).
    fn run_with(&mut self, triangles: &mut [[u32; 3]], reuse: bool) -> Result<(), String> {
        let dicts = self.pre_or_post(triangles, false, None)?;
        let dicts = self.first(triangles, reuse.then_some(dicts))?;
        let dicts = dicts.map(|mut d| {
            d.refresh(triangles, &self.touched);
            d
        });
        self.pre_or_post(triangles, true, dicts)?;
        if self.triangle_cc.contains(&-1) {
            return Err("all face should find their CC".into());
        }
        Ok(())
    }

    /// The per-vertex opposite-edge dicts, built from `triangles` as they are now, as one CSR
    /// (vertex `v`'s dict is `entries[start[v]..start[v + 1]]`): each vertex's entries in face
    /// order, a repeated key keeping its first place and taking the later face, as a dict does.
    fn face_groups(&self, triangles: &[[u32; 3]]) -> (Vec<usize>, Vec<EdgeFace>) {
        let n = self.coords.len();
        let mut start = vec![0usize; n + 1];
        for f in triangles {
            for &x in f {
                start[x as usize + 1] += 1;
            }
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut raw = vec![((0, 0), 0); 3 * triangles.len()];
        for (fi, f) in triangles.iter().enumerate() {
            for (x, key) in [(f[0], edge_key(f[1], f[2])), (f[1], edge_key(f[2], f[0])), (f[2], edge_key(f[0], f[1]))] {
                raw[fill[x as usize]] = (key, fi);
                fill[x as usize] += 1;
            }
        }
        let mut entries: Vec<EdgeFace> = Vec::with_capacity(raw.len());
        let mut dict_start = Vec::with_capacity(n + 1);
        dict_start.push(0);
        for v in 0..n {
            let at = entries.len();
            for &(key, fi) in &raw[start[v]..start[v + 1]] {
                match entries[at..].iter_mut().find(|e| e.0 == key) {
                    Some(e) => e.1 = fi,
                    None => entries.push((key, fi)),
                }
            }
            dict_start.push(entries.len());
        }
        (dict_start, entries)
    }

    /// `NM_oneCC` / `NM_oneCC_post`: the face groups of a vertex's link components.
    fn one_cc(d: &[EdgeFace], post: bool) -> Result<Vec<Vec<usize>>, String> {
        let keys: Vec<(u32, u32)> = d.iter().map(|e| e.0).collect();
        let graph = PyGraph::from_edges(&keys);
        let mut out = Vec::new();
        let mut n_all = 0;
        for comp in graph.connected_components() {
            if comp.len() < 2 {
                return Err("[NM] graph single node, why".into());
            }
            let order = comp.order();
            let edges = graph.edges_of(&order);
            let faces: Vec<usize> = edges
                .iter()
                .map(|&(a, b)| dict_get(d, edge_key(a, b)))
                .collect();
            n_all += faces.len();
            if post {
                let is_tree = order.len() == edges.len() + 1;
                if !is_tree && order.len() != edges.len() {
                    return Err("[NM] post not manifold".into());
                }
            }
            out.push(faces);
        }
        if n_all != d.len() {
            return Err("[NM] not equal, why".into());
        }
        Ok(out)
    }

    /// `pre` (`post` false) or `post`; `built` are the dicts of the triangles as they are now, if
    /// made before. Returns the dicts it read (those of the triangles before this pass).
    fn pre_or_post(&mut self, triangles: &mut [[u32; 3]], post: bool, built: Option<LinkDicts>) -> Result<LinkDicts, String> {
        let dicts = match built {
            Some(d) => d,
            None => {
                let (start, entries) = self.face_groups(triangles);
                LinkDicts::of(start, entries)
            }
        };
        for v in 0..dicts.vertices() {
            let d = dicts.dict(v);
            if d.is_empty() {
                continue;
            }
            // A connected link gives one class: nothing to split. Before `first` nothing else
            // happens; after it the class's face groups are united, which changes nothing when
            // they already share one root (path compression aside, which no result sees).
            if self.link_is_one_class(d, dicts.shape(v).is_some(), post) {
                continue;
            }
            let classes = Self::one_cc(d, post)?;
            let roots = if post {
                Some(self.union_f_cc(&classes))
            } else {
                None
            };
            if classes.len() == 1 {
                continue;
            }
            self.non_manifold = true;
            self.non_manifold_vertex_cnt += 1;
            self.generate_new_vertex(&classes, v as u32, triangles);
            if let Some(roots) = roots {
                self.update_face_cc(&classes, &roots);
            }
        }
        Ok(dicts)
    }

    /// Whether [`Self::one_cc`] would give one class and `union_f_cc` of it would unite nothing:
    /// the link is one cycle or path (`simple`: [`link_shape`] is `Some`; other links take the
    /// general path) and, in post, the faces' groups already have a single root.
    fn link_is_one_class(&mut self, d: &[EdgeFace], simple: bool, post: bool) -> bool {
        if !simple {
            return false;
        }
        if !post {
            return true;
        }
        let mut root = None;
        for &(_, f) in d {
            let c = self.triangle_cc[f];
            if c == -1 {
                continue;
            }
            let r = self.uf.find(c as usize);
            if *root.get_or_insert(r) != r {
                return false;
            }
        }
        true
    }

    /// `generate_new_vertex_for_NM`; returns `list(set(influenced_neighbor))`.
    fn generate_new_vertex(
        &mut self,
        classes: &[Vec<usize>],
        v: u32,
        triangles: &mut [[u32; 3]],
    ) -> Vec<u32> {
        let mut face_new: Vec<(usize, u32)> = Vec::new();
        for group in &classes[1..] {
            let id = self.push_copy(v as usize, group.clone());
            for &f in group {
                match face_new.iter_mut().find(|e| e.0 == f) {
                    Some(e) => e.1 = id,
                    None => face_new.push((f, id)),
                }
            }
        }
        let mut influenced = Vec::new();
        self.touched[v as usize] = true;
        for &(f, target) in &face_new {
            for &x in &triangles[f] {
                self.touched[x as usize] = true;
            }
            influenced.extend(triangles[f].iter().copied().filter(|&x| x != v));
            triangles[f] = triangles[f].map(|x| if x == v { target } else { x });
        }
        self.neighbor_faces[v as usize] = classes[0].clone();
        set_order_ints(influenced)
    }

    fn edge_to_face(&self, v: u32, triangles: &[[u32; 3]]) -> EdgeFaces {
        let mut d = EdgeFaces::new();
        self.edge_to_face_into(v, triangles, &mut d);
        d
    }

    /// [`Self::edge_to_face`] into `d` (cleared first), so one buffer serves every vertex.
    fn edge_to_face_into(&self, v: u32, triangles: &[[u32; 3]], d: &mut EdgeFaces) {
        d.clear();
        for &f in &self.neighbor_faces[v as usize] {
            // The face's other two corners, in face order.
            let mut e = [0u32; 3];
            let mut k = 0;
            for &x in &triangles[f] {
                if x != v {
                    e[k] = x;
                    k += 1;
                }
            }
            assert!(k >= 2, "face {f} has two other corners");
            dict_set(d, edge_key(e[0], e[1]), f);
        }
    }

    /// `first`; `pre` are the dicts `pre` read, which are this pass's dicts too for every vertex
    /// `pre` did not touch ([`LinkDicts`]); without them every dict is built here. Returns them
    /// again.
    fn first(&mut self, triangles: &mut [[u32; 3]], pre: Option<LinkDicts>) -> Result<Option<LinkDicts>, String> {
        // Each list grows once, to its final length (growing by pushes was several allocations
        // per vertex).
        let mut more = vec![0u32; self.coords.len()];
        for f in triangles.iter() {
            for &x in f {
                more[x as usize] += 1;
            }
        }
        for (list, &k) in self.neighbor_faces.iter_mut().zip(&more) {
            list.reserve_exact(k as usize);
        }
        for (fi, f) in triangles.iter().enumerate() {
            for &x in f {
                self.neighbor_faces[x as usize].push(fi);
            }
        }
        let mut nm_verts: Vec<u32> = Vec::new();
        let mut mani_verts: Vec<u32> = Vec::new();
        let mut nm_cycle: Vec<u32> = Vec::new();
        let mut links = Links::with_vertices(self.coords.len());
        let mut d = EdgeFaces::new();
        let mut shape_nodes: Vec<u32> = Vec::new();
        let mut slots = NodeSlots::with_vertices(self.coords.len());
        for v in 0..self.coords.len() {
            let n = self.neighbor_faces[v].len();
            if n == 0 {
                links.close();
                continue;
            }
            self.max_edge_num = self.max_edge_num.max(n);
            if n > NM_MAX_EDGE_GRAPH {
                return Err(format!(
                    "[NM] edge graph edges exceed limit: {n} > {NM_MAX_EDGE_GRAPH}"
                ));
            }
            let (nonmani, is_cycle) = match &pre {
                // (`touched` covers the copies: every vertex beyond `pre`'s dicts.)
                Some(p) if !self.touched[v] => self.init_edge_graph(v, p.dict(v), p.shape(v), &mut links)?,
                _ => {
                    self.edge_to_face_into(v as u32, triangles, &mut d);
                    shape_nodes.clear();
                    let nodes = link_shape(&d, &mut slots, &mut shape_nodes).map(|_| &shape_nodes[..]);
                    self.init_edge_graph(v, &d, nodes, &mut links)?
                }
            };
            if nonmani {
                nm_verts.push(v as u32);
                if is_cycle {
                    nm_cycle.push(v as u32);
                }
            } else {
                mani_verts.push(v as u32);
            }
        }
        self.non_manifold_vertex_cnt += nm_verts.len();
        if !nm_verts.is_empty() {
            self.non_manifold = true;
        }
        if nm_verts.len() > NM_MAX_NONMANI_VERTS {
            return Err(format!(
                "[NM] NM_verts exceed limit: {} > {NM_MAX_NONMANI_VERTS}",
                nm_verts.len()
            ));
        }
        // Pre-components over manifold vertices (BFS through neighbour points).
        let mut nm_mask = vec![false; self.coords.len()];
        for &x in &nm_verts {
            nm_mask[x as usize] = true;
        }
        let is_nm = |x: u32| nm_mask[x as usize];
        let mut temp_cc: i64 = -1;
        let mut queue: std::collections::VecDeque<u32> = std::collections::VecDeque::new();
        for &m in &mani_verts {
            if self.pre_cc[m as usize].is_some() {
                continue;
            }
            temp_cc += 1;
            let t = temp_cc as usize;
            self.pre_cc[m as usize] = Some(t);
            queue.clear();
            queue.extend(
                links
                    .points(m)
                    .iter()
                    .copied()
                    .filter(|&e| !is_nm(e) && self.pre_cc[e as usize].is_none()),
            );
            while let Some(first) = queue.pop_front() {
                let fu = first as usize;
                if let Some(c) = self.pre_cc[fu] {
                    if c != t {
                        return Err("[NM] pre_CC_id wrong".into());
                    }
                    continue;
                }
                if self.nm_vert[fu] == Some(true) {
                    continue;
                }
                self.pre_cc[fu] = Some(t);
                let all = || links.points(first).iter().copied().filter(|&e| !is_nm(e));
                // The reference's `len(set(seen ids)) >= 2`: two different ids among them.
                let mut seen = all().filter_map(|e| self.pre_cc[e as usize]);
                if let Some(c0) = seen.next() {
                    if seen.any(|c| c != c0) {
                        return Err("[NM] pre_CC_id wrong".into());
                    }
                }
                queue.extend(all().filter(|&e| self.pre_cc[e as usize].is_none()));
            }
        }
        self.uf = UnionFind::new((temp_cc + 1) as usize);
        self.triangle_cc = vec![-1; triangles.len()];
        for &m in &mani_verts {
            let c = self.pre_cc[m as usize].unwrap() as i64;
            for &f in links.pure(m) {
                if self.triangle_cc[f] != -1 && self.triangle_cc[f] != c {
                    return Err("[NM] face cc wrong".into());
                }
                self.triangle_cc[f] = c;
            }
        }
        let mut next = nm_cycle.first().or(nm_verts.first()).copied();
        let mut influenced_queue: Vec<u32> = Vec::new();
        while !nm_verts.is_empty() {
            let v = next.expect("next non-manifold vertex");
            let groups = self.process_one(v, triangles)?;
            let roots = self.union_f_cc(&groups);
            let influenced = self.generate_new_vertex(&groups, v, triangles);
            influenced_queue.extend(influenced);
            self.update_face_cc(&groups, &roots);
            // find_next_nonmanivert
            nm_verts.retain(|&x| x != v);
            next = None;
            if nm_verts.is_empty() {
                break;
            }
            while let Some(c) = influenced_queue.pop() {
                if self.nm_processed[c as usize] || !nm_verts.contains(&c) {
                    continue;
                }
                next = Some(c);
                break;
            }
            if next.is_none() {
                next = Some(nm_verts[0]);
            }
        }
        Ok(pre)
    }

    /// `NM_init_edge_graph` + `find_cycle_or_chain`: (non-manifold?, the link's best is a cycle?).
    ///
    /// The reference takes the link's longest simple cycle (when the link has a cycle) or its
    /// longest BFS path (a tree), calls the vertex non-manifold when that misses an edge, and keeps
    /// the faces along it as the vertex's pure faces, which are only read for manifold vertices
    /// (and only as a set). A connected link's longest cycle or path takes every edge exactly when
    /// the link is one cycle or one path, i.e. when no node has three neighbours, so neither
    /// search is run: the verdict is the link's shape, and a manifold vertex's pure faces are all
    /// its faces.
    ///
    /// Appends the vertex's neighbour points and pure faces to `links` and closes its entry.
    ///
    /// `shape` is the link's nodes when [`link_shape`] of `d` is `Some`.
    fn init_edge_graph(&mut self, v: usize, d: &[EdgeFace], shape: Option<&[u32]>, links: &mut Links) -> Result<(bool, bool), String> {
        if let Some(nodes) = shape {
            self.nm_vert[v] = Some(false);
            links.pure.extend(d.iter().map(|e| e.1));
            links.points.extend_from_slice(nodes);
            links.close();
            return Ok((false, false));
        }
        let Some(facts) = LinkFacts::of(d) else {
            return Err("[NM] still meet 1v2cc situation, why".into());
        };
        // A connected link that is not a tree has a cycle of three or more nodes (faces have
        // distinct corners, so the link has no self-loop): the reference's search finds one.
        let is_cycle = !facts.tree;
        let nonmani = facts.branching;
        self.nm_vert[v] = Some(nonmani);
        links.points.extend(facts.nodes);
        if !nonmani {
            links.pure.extend(d.iter().map(|e| e.1));
        }
        links.close();
        Ok((nonmani, is_cycle))
    }

    /// `max_cycle_rule` on one link component.
    fn max_cycle_rule(&mut self, view: &View, d: &[EdgeFace]) -> Result<(Vec<u32>, bool), String> {
        if view.is_tree() {
            return Ok((longest_path(view), false));
        }
        let cycles: Vec<Vec<u32>> = view
            .simple_cycles()
            .into_iter()
            .filter(|c| c.len() != 2)
            .collect();
        if cycles.is_empty() {
            return Err("can not find cycle ?".into());
        }
        if cycles.len() == 1 {
            return Ok((cycles[0].clone(), true));
        }
        let mut final_idx = 0usize;
        let mut min_cc = 1000usize;
        let mut max_len = 0usize;
        for (idx, cycle) in cycles.iter().enumerate() {
            let ccs: Vec<usize> = (0..cycle.len())
                .map(|i| dict_get(d, edge_key(cycle[i], cycle[(i + 1) % cycle.len()])))
                .filter_map(|f| (self.triangle_cc[f] != -1).then_some(self.triangle_cc[f] as usize))
                .collect();
            let cnt = self.uf.group_num(&ccs);
            if cnt < min_cc {
                min_cc = cnt;
                final_idx = idx;
                max_len = cycle.len();
            }
            if cnt == min_cc && cycle.len() > max_len {
                final_idx = idx;
                max_len = cycle.len();
            }
        }
        Ok((cycles[final_idx].clone(), true))
    }

    /// `NM_process_one`: the face groups of a non-manifold vertex.
    fn process_one(&mut self, v: u32, triangles: &[[u32; 3]]) -> Result<Vec<Vec<usize>>, String> {
        self.nm_processed[v as usize] = true;
        let d = self.edge_to_face(v, triangles);
        let keys: Vec<(u32, u32)> = d.iter().map(|e| e.0).collect();
        let mut graph = PyGraph::from_edges(&keys);
        let origraph = graph.py_copy();
        let mut cycle_list: Vec<Vec<u32>> = Vec::new();
        let mut chain_list: Vec<Vec<u32>> = Vec::new();
        loop {
            let comps = graph.connected_components();
            if comps.is_empty() {
                break;
            }
            for comp in comps {
                let nodes = comp.order();
                if nodes.len() == 1 {
                    graph.remove_nodes(&nodes);
                    continue;
                }
                let order = graph.subgraph_order(&nodes);
                let (found, is_cycle) = {
                    let view = View {
                        graph: &graph,
                        order,
                    };
                    self.max_cycle_rule(&view, &d)?
                };
                if !found.is_empty() {
                    graph.remove_nodes(&found);
                    if is_cycle {
                        cycle_list.push(found);
                    } else {
                        chain_list.push(found);
                    }
                }
            }
        }
        let key_edges = |nb: &[u32]| -> Vec<(u32, u32)> {
            origraph
                .edges_of(nb)
                .into_iter()
                .map(|(a, b)| edge_key(a, b))
                .collect()
        };
        let mut f_cycle: Vec<Vec<usize>> = Vec::new();
        let mut out_cycle: Vec<(u32, u32)> = Vec::new();
        for cycle in &cycle_list {
            let all = key_edges(cycle);
            if all.len() != cycle.len() {
                let ce: Vec<(u32, u32)> = (0..cycle.len())
                    .map(|i| edge_key(cycle[i], cycle[(i + 1) % cycle.len()]))
                    .collect();
                f_cycle.push(ce.iter().map(|&e| dict_get(&d, e)).collect());
                for e in all {
                    if ce.contains(&e) {
                        continue;
                    }
                    if cycle.contains(&e.0) && cycle.contains(&e.1) {
                        f_cycle.push(vec![dict_get(&d, e)]);
                    } else {
                        out_cycle.push(e);
                    }
                }
            } else {
                f_cycle.push(all.iter().map(|&e| dict_get(&d, e)).collect());
            }
        }
        let mut out_chain: Vec<(u32, u32)> = Vec::new();
        for chain in &chain_list {
            let ce: Vec<(u32, u32)> = chain.windows(2).map(|w| edge_key(w[0], w[1])).collect();
            out_chain.extend(key_edges(chain).into_iter().filter(|e| !ce.contains(e)));
        }
        let mut f_chain: Vec<Vec<usize>> = Vec::new();
        for chain in &chain_list {
            let mut ce: Vec<(u32, u32)> = chain.windows(2).map(|w| edge_key(w[0], w[1])).collect();
            let base = ce.clone();
            let start: Vec<(u32, u32)> = key_edges(&chain[..1])
                .into_iter()
                .filter(|e| !base.contains(e))
                .collect();
            let end: Vec<(u32, u32)> = key_edges(&chain[chain.len() - 1..])
                .into_iter()
                .filter(|e| !base.contains(e))
                .collect();
            ce.extend(start.iter().take(1));
            if let Some(s0) = start.first() {
                out_chain.retain(|x| x != s0);
                out_cycle.retain(|x| x != s0);
            }
            ce.extend(end.iter().take(1));
            if let Some(e0) = end.first() {
                out_chain.retain(|x| x != e0);
                out_cycle.retain(|x| x != e0);
            }
            f_chain.push(ce.iter().map(|&e| dict_get(&d, e)).collect());
        }
        let mut all_groups = f_cycle;
        all_groups.extend(f_chain);
        let out_all: Vec<(u32, u32)> = out_cycle.into_iter().chain(out_chain).collect();
        if !out_all.is_empty() {
            for e in set_order_pairs(out_all) {
                all_groups.push(vec![dict_get(&d, e)]);
            }
        }
        let flat: Vec<usize> = all_groups.iter().flatten().copied().collect();
        let distinct = set_order_ints(flat.iter().map(|&f| f as u32)).len();
        if distinct != d.len() || distinct != flat.len() || all_groups.is_empty() {
            return Err("non-manifold wrong".into());
        }
        Ok(all_groups)
    }

    fn union_f_cc(&mut self, groups: &[Vec<usize>]) -> Vec<i64> {
        groups
            .iter()
            .map(|g| {
                let ccs: Vec<usize> = g
                    .iter()
                    .filter_map(|&f| {
                        (self.triangle_cc[f] != -1).then_some(self.triangle_cc[f] as usize)
                    })
                    .collect();
                if ccs.is_empty() {
                    -1
                } else {
                    self.uf.union_group(&ccs) as i64
                }
            })
            .collect()
    }

    fn update_face_cc(&mut self, groups: &[Vec<usize>], roots: &[i64]) {
        for (g, &root) in groups.iter().zip(roots) {
            if root == -1 {
                let id = self.uf.extend() as i64;
                for &f in g {
                    self.triangle_cc[f] = id;
                }
            } else {
                for &f in g {
                    if self.triangle_cc[f] == -1 {
                        self.triangle_cc[f] = root;
                    }
                }
            }
        }
    }
}

/// The longest BFS path over every start node in view order (first strictly longer wins).
fn longest_path(view: &View) -> Vec<u32> {
    let mut best: Vec<u32> = Vec::new();
    for &n in &view.order {
        // The first strictly longer path of `n`'s BFS paths, if any beats `best`, is its first
        // longest one.
        let p = view.first_longest_path(n);
        if p.len() > best.len() {
            best = p;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(edges: &[(u32, u32)]) -> EdgeFaces {
        edges.iter().enumerate().map(|(f, &(a, b))| (edge_key(a, b), f)).collect()
    }

    /// Everything [`NmState::run_with`] produces, with `reuse` on or off.
    fn split(triangles: &[[u32; 3]], reuse: bool) -> Result<(Vec<[u32; 3]>, Vec<u32>, Vec<i64>, Vec<usize>, [usize; 3], bool), String> {
        let n = triangles.iter().flatten().max().map_or(0, |&m| m + 1);
        let mut nm = NmState::new((0..n).map(|i| [i, 0, 0]).collect());
        let mut t = triangles.to_vec();
        nm.run_with(&mut t, reuse)?;
        let counts = [nm.non_manifold_vertex_cnt, nm.non_manifold_born_vert_num, nm.max_edge_num];
        Ok((t, nm.copy_of, nm.triangle_cc, nm.uf.parent, counts, nm.non_manifold))
    }

    /// Faces with distinct corners and distinct vertex sets, as [`super::super::structure`]
    /// hands them over.
    fn faces_of(raw: &[(u32, u32, u32)]) -> Vec<[u32; 3]> {
        let mut seen = std::collections::HashSet::new();
        raw.iter()
            .map(|&(a, b, c)| [a, b, c])
            .filter(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2])
            .filter(|f| {
                let mut s = *f;
                s.sort_unstable();
                seen.insert(s)
            })
            .collect()
    }

    #[test]
    fn reused_dicts_agree_on_splits_in_every_pass() {
        // A bowtie at 0 (split by `pre`), whose copy's faces also meet a fin of three faces on
        // edge 1–7 (split by `first`), beside a plain strip.
        let mesh = faces_of(&[(0, 1, 2), (0, 2, 3), (0, 4, 5), (0, 5, 6), (1, 7, 2), (1, 7, 8), (7, 1, 9), (10, 11, 12), (11, 13, 12)]);
        let simple = split(&mesh, false);
        assert_eq!(split(&mesh, true), simple);
        let (_, copy_of, ..) = simple.expect("splits");
        assert!(copy_of.len() > 15, "both passes made copies: {copy_of:?}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]
        /// Reusing `pre`'s dicts for the vertices no split touched gives what building every
        /// pass's dicts afresh gives (or the same error), on small triangle soups over few
        /// vertices: links with several components, branches and fins in every combination.
        #[test]
        fn reused_dicts_agree_with_fresh_ones(raw in proptest::collection::vec((0u32..9, 0u32..9, 0u32..9), 1..24)) {
            let mesh = faces_of(&raw);
            proptest::prop_assert_eq!(split(&mesh, true), split(&mesh, false));
        }
    }

    /// A dict of the link edges `e` as the passes build it (a repeated key keeps its first place).
    fn link_dict(e: &[(u32, u32)]) -> EdgeFaces {
        let mut d = EdgeFaces::new();
        for (f, &(a, b)) in e.iter().enumerate() {
            dict_set(&mut d, edge_key(a, b), f);
        }
        d
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]
        /// The stamped slot table gives what the linear search gives, call after call on one
        /// scratch (stale entries of earlier calls must not leak), for links of up to 8 edges (the
        /// 16-node tables) and more (the 64-node ones), over small ids and a few large ones (the
        /// table grows). The scratch's stamp starts near its wrap-around.
        #[test]
        fn link_shape_agrees_with_the_search(
            links in proptest::collection::vec(
                proptest::collection::vec(
                    (proptest::prop_oneof![0u32..12, 1000u32..1003], proptest::prop_oneof![0u32..12, 1000u32..1003]),
                    1..20,
                ),
                1..12,
            ),
            near_wrap in 0u32..4,
        ) {
            let mut slots = NodeSlots::with_vertices(4);
            slots.stamp = u32::MAX - near_wrap;
            for e in &links {
                let d = link_dict(e);
                let (mut fast, mut simple) = (vec![7u32], vec![7u32]);
                let r = link_shape(&d, &mut slots, &mut fast);
                proptest::prop_assert_eq!(r, link_shape_search(&d, &mut simple), "{:?}", e);
                proptest::prop_assert_eq!(&fast, &simple);
            }
        }
    }

    #[test]
    fn link_shape_rings_and_paths_of_every_size_agree_with_the_search() {
        // Every cycle and path length the tables meet, with shuffled ids, on one scratch.
        let mut slots = NodeSlots::default();
        for k in 2..70u32 {
            let id = |i: u32| (i * 7919 + 13) % 10007;
            let ring: Vec<(u32, u32)> = (0..k).map(|i| (id(i), id((i + 1) % k))).collect();
            let path: Vec<(u32, u32)> = (0..k).map(|i| (id(i), id(i + 1))).collect();
            for e in [&ring, &path] {
                let d = link_dict(e);
                let (mut fast, mut simple) = (Vec::new(), Vec::new());
                assert_eq!(link_shape(&d, &mut slots, &mut fast), link_shape_search(&d, &mut simple), "{e:?}");
                assert_eq!(fast, simple);
            }
        }
    }

    #[test]
    fn link_shape_finds_cycles_and_paths_only() {
        // One scratch for every call, as in the passes.
        let slots = std::cell::RefCell::new(NodeSlots::default());
        let shape = |e: &[(u32, u32)]| {
            let mut nodes = vec![99];
            let r = link_shape(&link(e), &mut slots.borrow_mut(), &mut nodes).map(|c| (c, nodes[1..].to_vec()));
            if r.is_none() {
                assert_eq!(nodes, [99], "nodes untouched when not simple");
            }
            r
        };
        assert_eq!(shape(&[(5, 7), (7, 9), (5, 9)]), Some((true, vec![5, 7, 9])));
        assert_eq!(shape(&[(3, 1), (3, 2)]), Some((false, vec![1, 3, 2])));
        assert_eq!(shape(&[(1, 2)]), Some((false, vec![1, 2])));
        // two triangles, a star, a triangle plus a separate edge, a self-loop
        assert_eq!(shape(&[(1, 2), (2, 3), (1, 3), (4, 5), (5, 6), (4, 6)]), None);
        assert_eq!(shape(&[(0, 1), (0, 2), (0, 3)]), None);
        assert_eq!(shape(&[(1, 2), (2, 3), (1, 3), (4, 5)]), None);
        assert_eq!(shape(&[(1, 1)]), None);
        // more than 8 edges (the 64-node tables): a 10-cycle, a 12-path, two 5-cycles, and a path
        // of 64 edges, whose 65 nodes are more than the tables hold
        let ring: Vec<(u32, u32)> = (0..10).map(|i| (i, (i + 1) % 10)).collect();
        assert_eq!(shape(&ring), Some((true, (0..10).collect())));
        let path: Vec<(u32, u32)> = (0..12).map(|i| (i, i + 1)).collect();
        assert_eq!(shape(&path), Some((false, (0..13).collect())));
        let two: Vec<(u32, u32)> = (0..10).map(|i| (i, if i % 5 == 4 { i - 4 } else { i + 1 })).collect();
        assert_eq!(shape(&two), None);
        let long: Vec<(u32, u32)> = (0..64).map(|i| (i, i + 1)).collect();
        assert_eq!(shape(&long), None);
        assert_eq!(shape(&long[..63]), Some((false, (0..64).collect())));
        // the same verdict as networkx's reading through PyGraph
        for e in [&[(5u32, 7u32), (7, 9), (5, 9)][..], &[(3, 1), (3, 2)], &[(0, 1), (0, 2), (0, 3)]] {
            let g = PyGraph::from_edges(&link(e).iter().map(|x| x.0).collect::<Vec<_>>());
            let mut nodes = Vec::new();
            if link_shape(&link(e), &mut slots.borrow_mut(), &mut nodes).is_some() {
                assert_eq!(g.nodes, nodes);
            }
        }
    }
}
