//! `edgerunner`: EdgeRunner's meto `LR_ABSCO` engine (tokenizers.md §3), golden suffix
//! `edgerunner`. Works on any grid size (512 bins in the reference protocol, 128 under `common`).
//!
//! Tokens: `L = 0`, `R = 1`, `BOM = 2`, coordinate `c` → `c + 3`. A submesh is
//! `BOM x y z x y z x y z` (its first face: tip, start, end) followed by `op x y z` per further face
//! of its chain; an E face emits nothing and ends the chain. Hence `T = 4F + 6S` for `S` submeshes.
//! A vertex occurrence of a chain face spans the op token *and* the three coordinates (golden
//! `vertex_occurrences` do the same); the three vertices after a BOM span three tokens each.
//!
//! Half-edge build (§3.2), reproduced literally:
//! * half-edge `j` of face `[t0, t1, t2]` has tip `t[j]`, start `t[j+1]`, end `t[j+2]`, next
//!   `he[j+1]`, prev `he[j+2]`;
//! * twins by undirected edge: the first two half-edges on an edge (input face order, then `j`)
//!   are paired whatever their orientation; a third or later gets no twin (a fin is a boundary);
//!   both ends of every twin-less half-edge are marked visited before encoding;
//! * each face orders its half-edges with libstdc++'s 3-element insertion sort under
//!   `less(a, b) = a.twin none ? true : b.twin none ? false : |a.twin.tip − a.tip| < |b.twin.tip − b.tip|`
//!   (lengths of integer grid vectors compared exactly: squared lengths of grid vectors are exact in
//!   f32 and distinct integers have distinct f32 square roots in this range);
//! * faces are sorted by centroid (y, z, x) — compared as exact integer coordinate sums, which is
//!   what the f32 mean of three grid points orders by — then connected components (through twins)
//!   are labelled in that order and faces re-sorted by (component, centroid). Both sorts are
//!   libstdc++'s `std::sort` reproduced step for step ([`crate::libstdcxx_sort`]), so faces with equal
//!   centroids (duplicate faces, mirrored pairs) come out in the reference's order. A stable sort
//!   (what tokenizers.md §3.2 suggests) diverges from the goldens on 4 of the 24 corpus meshes,
//!   always at such a tie; the emulation matches all 30 goldens.
//!
//! Encoding (§3.3): every unvisited face in that order starts a submesh at its first half-edge.
//! A chain face is flipped (start/end and next/prev swapped on all three half-edges) when its
//! shared edge does not run opposite to the twin it was entered from, so the encoded orientation
//! is the first face's; [`Encoding::mesh`] holds faces as encoded (flipped ones flipped).
//! Ops: tip unvisited (C) → mark it, `L`, go right (`next.twin`); both neighbours done (E) → stop;
//! only left done → `L`, right; only right done → `R`, left (`prev.twin`); neither (S) → compare the
//! lengths of the two boundary loops (walk `next` from `next.twin`, pivoting through unvisited
//! faces with `twin.next`, until back at the start; mirror with `prev`), `L` if the left loop is
//! strictly shorter else `R`; the other side is pushed on a LIFO stack and started (BOM) after the
//! current chain, unless it was reached meanwhile.
//!
//! Every face is encoded exactly once and every face the walk enters shares the entering edge's
//! two grid points, so the decoder rebuilds every face, orientation included, on any input:
//! fins, duplicate faces, collapsed faces (`[a, a, b]`), mixed orientation and isolated faces
//! (each is its own submesh). Two guards the reference lacks. (1) A collapsed face `[a, b, a]`
//! whose corner `b` occurs in no other face has its two `a–b` half-edges twinned with each other;
//! the C op (new tip) would re-enter that same face, so a C op whose right neighbour is already
//! visited is decided like a visited tip instead ([`Trace::c_ops_redirected`]; zero on the whole
//! shared corpus under both protocols). (2) On inconsistently oriented unvisited regions the loop
//! walk need not return to its start; it is cut after
//! `6·(half-edges) + 16` steps and that side counts as infinitely long (the reference would not
//! terminate; it never happened on the shared corpus).

use mesh::prep::reference::edgerunner::edgerunner_reference;
use mesh::prep::{PrepError, Prepared};
use mesh::{Mesh, QuantizedMesh};

use crate::libstdcxx_sort::libstdcxx_sort;
use crate::amt::Welder;
use crate::{Decoded, EncodeError, Encoding, Occurrence, Options, Token, Tokenizer};

/// Op token `L`.
pub const OP_L: Token = 0;
/// Op token `R`.
pub const OP_R: Token = 1;
/// Begin-of-submesh token.
pub const OP_BOM: Token = 2;
/// Coordinate `c` is token `c + COORD_BASE`.
pub const COORD_BASE: Token = 3;

const NONE: u32 = u32::MAX;

/// What the encoder did to one face, in visit order (the golden `face_order` / `face_type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaceOp {
    L,
    R,
    /// E: the chain ended here (golden `face_type` 2).
    End,
}

/// Encoder trace beside the tokens: the input index of each face in visit order, the op it
/// emitted, and the number of submeshes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Trace {
    pub face_order: Vec<u32>,
    pub face_type: Vec<FaceOp>,
    pub submeshes: usize,
    /// S-op loop walks cut by the step guard before the comparison was decided (module docs, guard 2).
    pub loop_walks_cut: usize,
    /// C ops whose right neighbour was already visited (module docs, guard 1).
    pub c_ops_redirected: usize,
}

/// The EdgeRunner tokenizer (no options apply).
#[derive(Clone, Debug, Default)]
pub struct EdgeRunner;

impl EdgeRunner {
    /// Registry constructor.
    pub fn boxed(_: &Options) -> Box<dyn Tokenizer> {
        Box::new(EdgeRunner)
    }
}

#[derive(Clone, Copy)]
struct HalfEdge {
    tip: u32,
    s: u32,
    e: u32,
    n: u32,
    p: u32,
    twin: u32,
}

struct HalfEdgeMesh<'a> {
    q: &'a [[u32; 3]],
    he: Vec<HalfEdge>,
    /// Per face its three half-edges, sorted (`first[f][0]` starts a submesh).
    first: Vec<[u32; 3]>,
}

fn dist2(a: [u32; 3], b: [u32; 3]) -> u64 {
    (0..3).map(|k| (a[k] as i64 - b[k] as i64).pow(2) as u64).sum()
}

impl<'a> HalfEdgeMesh<'a> {
    fn build(m: &'a QuantizedMesh) -> Self {
        let nf = m.faces.len();
        let mut he = Vec::with_capacity(3 * nf);
        for (f, t) in m.faces.iter().enumerate() {
            let base = 3 * f as u32;
            for j in 0..3 {
                he.push(HalfEdge {
                    tip: t[j],
                    s: t[(j + 1) % 3],
                    e: t[(j + 2) % 3],
                    n: base + ((j + 1) % 3) as u32,
                    p: base + ((j + 2) % 3) as u32,
                    twin: NONE,
                });
            }
        }
        // Pair by undirected edge in half-edge index order (= input face order, then j): bucket
        // half-edges by their smaller end (counting sort keeps index order), then group each small
        // bucket by the larger end.
        let nv = m.vertices.len();
        let mut bucket_start = vec![0u32; nv + 1];
        for x in &he {
            bucket_start[x.s.min(x.e) as usize + 1] += 1;
        }
        for v in 0..nv {
            bucket_start[v + 1] += bucket_start[v];
        }
        let mut fill = bucket_start.clone();
        let mut by_min: Vec<(u32, u32)> = vec![(0, 0); he.len()];
        for (h, x) in he.iter().enumerate() {
            let slot = &mut fill[x.s.min(x.e) as usize];
            by_min[*slot as usize] = (x.s.max(x.e), h as u32);
            *slot += 1;
        }
        for v in 0..nv {
            let bucket = &mut by_min[bucket_start[v] as usize..bucket_start[v + 1] as usize];
            bucket.sort_unstable();
            let mut i = 0;
            while i < bucket.len() {
                let mut j = i + 1;
                while j < bucket.len() && bucket[j].0 == bucket[i].0 {
                    j += 1;
                }
                if j - i >= 2 {
                    let (a, b) = (bucket[i].1, bucket[i + 1].1);
                    he[a as usize].twin = b;
                    he[b as usize].twin = a;
                }
                i = j;
            }
        }
        let mut first = Vec::with_capacity(nf);
        for f in 0..nf as u32 {
            let mut arr = [3 * f, 3 * f + 1, 3 * f + 2];
            // Length across each half-edge (to its twin's tip); `None` without a twin.
            let across = |h: u32| -> Option<u64> {
                let x = he[h as usize];
                (x.twin != NONE).then(|| dist2(m.vertices[he[x.twin as usize].tip as usize], m.vertices[x.tip as usize]))
            };
            let lens = [across(arr[0]), across(arr[1]), across(arr[2])];
            let less = |a: u32, b: u32| -> bool {
                match (lens[(a - 3 * f) as usize], lens[(b - 3 * f) as usize]) {
                    (None, _) => true,
                    (_, None) => false,
                    (Some(la), Some(lb)) => la < lb,
                }
            };
            // libstdc++ __insertion_sort; the inner loop cannot pass index 0 because
            // `less(x, arr[0])` was false.
            for i in 1..3 {
                let x = arr[i];
                if less(x, arr[0]) {
                    arr.copy_within(0..i, 1);
                    arr[0] = x;
                } else {
                    let mut j = i;
                    while less(x, arr[j - 1]) {
                        arr[j] = arr[j - 1];
                        j -= 1;
                    }
                    arr[j] = x;
                }
            }
            first.push(arr);
        }
        HalfEdgeMesh { q: &m.vertices, he, first }
    }

    fn face_of(h: u32) -> usize {
        (h / 3) as usize
    }

    /// Face visiting order (module docs): centroid (y, z, x), then (component, centroid), both
    /// with the libstdc++ sort.
    fn face_sequence(&self) -> Vec<u32> {
        let nf = self.first.len();
        // Centroid key (y, z, x) as exact coordinate sums (each < 2³⁴) packed into one integer.
        let sums: Vec<u128> = (0..nf)
            .map(|f| {
                let h = &self.he[3 * f];
                let (a, b, c) = (self.q[h.tip as usize], self.q[h.s as usize], self.q[h.e as usize]);
                let sum = |k: usize| a[k] as u128 + b[k] as u128 + c[k] as u128;
                sum(1) << 68 | sum(2) << 34 | sum(0)
            })
            .collect();
        // Sorting (key, face) pairs makes exactly the comparisons and moves of sorting faces
        // under the key comparator, with the keys next to the ids.
        let mut keyed: Vec<(u128, u32)> = (0..nf as u32).map(|f| (sums[f as usize], f)).collect();
        libstdcxx_sort(&mut keyed, |a, b| a.0 < b.0);
        let order: Vec<u32> = keyed.iter().map(|k| k.1).collect();
        let mut comp = vec![u32::MAX; nf];
        let mut n_comp = 0;
        let mut queue = Vec::new();
        for &f in &order {
            if comp[f as usize] != u32::MAX {
                continue;
            }
            comp[f as usize] = n_comp;
            queue.push(f);
            while let Some(g) = queue.pop() {
                for k in 0..3 {
                    let t = self.he[3 * g as usize + k].twin;
                    if t != NONE {
                        let gf = Self::face_of(t);
                        if comp[gf] == u32::MAX {
                            comp[gf] = n_comp;
                            queue.push(gf as u32);
                        }
                    }
                }
            }
            n_comp += 1;
        }
        let mut keyed: Vec<(u32, u128, u32)> = order.iter().map(|&f| (comp[f as usize], sums[f as usize], f)).collect();
        libstdcxx_sort(&mut keyed, |a, b| (a.0, a.1) < (b.0, b.1));
        keyed.into_iter().map(|k| k.2).collect()
    }

    fn flip(&mut self, f: usize) {
        for h in &mut self.he[3 * f..3 * f + 3] {
            std::mem::swap(&mut h.s, &mut h.e);
            std::mem::swap(&mut h.n, &mut h.p);
        }
    }

    /// S op: is the left loop (walked `next`-wise from `right_start`, the twin across
    /// `next`) strictly shorter than the right loop (walked `prev`-wise from `left_start`)? Both
    /// walks advance one boundary edge at a time, so the cost is twice the shorter loop, not the
    /// sum. A walk cut by the step guard counts as infinitely long. Also returns how many walks
    /// hit the guard before the answer was known.
    fn left_loop_shorter(&self, right_start: u32, left_start: u32, face_done: &[bool]) -> (bool, usize) {
        let cap = 6 * self.he.len() + 16;
        let mut left = LoopWalk { start: right_start, cur: right_start, steps: 0, forward: true };
        let mut right = LoopWalk { start: left_start, cur: left_start, steps: 0, forward: false };
        loop {
            let l = left.advance(self, face_done, cap);
            if l == WalkStatus::Cut {
                return (false, 1);
            }
            let r = right.advance(self, face_done, cap);
            match (l, r) {
                (WalkStatus::Closed, _) => return (r != WalkStatus::Closed, (r == WalkStatus::Cut) as usize),
                (_, WalkStatus::Closed) => return (false, 0),
                (WalkStatus::Running, WalkStatus::Cut) => loop {
                    match left.advance(self, face_done, cap) {
                        WalkStatus::Closed => return (true, 1),
                        WalkStatus::Cut => return (false, 2),
                        WalkStatus::Running => {}
                    }
                },
                _ => {}
            }
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum WalkStatus {
    Running,
    Closed,
    Cut,
}

/// One boundary-loop walk (module docs): from `start`, step along the face (`next` or `prev`),
/// pivot through unvisited faces with `twin.next` / `twin.prev`, count one boundary edge, until
/// back at `start`.
struct LoopWalk {
    start: u32,
    cur: u32,
    steps: usize,
    forward: bool,
}

impl LoopWalk {
    fn advance(&mut self, hm: &HalfEdgeMesh, face_done: &[bool], cap: usize) -> WalkStatus {
        let step = |h: u32| if self.forward { hm.he[h as usize].n } else { hm.he[h as usize].p };
        let mut cur = step(self.cur);
        loop {
            let t = hm.he[cur as usize].twin;
            if t == NONE || face_done[HalfEdgeMesh::face_of(t)] {
                break;
            }
            cur = step(t);
            self.steps += 1;
            if self.steps > cap {
                return WalkStatus::Cut;
            }
        }
        self.cur = cur;
        self.steps += 1;
        if cur == self.start {
            WalkStatus::Closed
        } else if self.steps > cap {
            WalkStatus::Cut
        } else {
            WalkStatus::Running
        }
    }
}

/// Encodes `m` and also returns the encoder trace (for golden comparisons and diagnostics).
/// Fails only on a mesh without faces. Face indices must be in range (the [`QuantizedMesh`]
/// invariant).
pub fn encode_with_trace(m: &QuantizedMesh) -> Result<(Encoding, Trace), EncodeError> {
    if m.faces.is_empty() {
        return Err(EncodeError::Empty);
    }
    let nf = m.faces.len();
    let mut hm = HalfEdgeMesh::build(m);
    let mut vertex_done = vec![false; m.vertices.len()];
    for h in &hm.he {
        if h.twin == NONE {
            vertex_done[h.s as usize] = true;
            vertex_done[h.e as usize] = true;
        }
    }
    let mut face_done = vec![false; nf];
    let mut tokens: Vec<Token> = Vec::with_capacity(4 * nf + 64);
    let mut occurrences = Vec::with_capacity(nf + 64);
    let mut faces_out = Vec::with_capacity(nf);
    let mut trace = Trace { face_order: Vec::with_capacity(nf), face_type: Vec::with_capacity(nf), submeshes: 0, loop_walks_cut: 0, c_ops_redirected: 0 };
    let mut deferred: Vec<u32> = Vec::new();
    let emit_vertex = |tokens: &mut Vec<Token>, v: u32| tokens.extend(m.vertices[v as usize].iter().map(|&c| c + COORD_BASE));

    for f0 in hm.face_sequence() {
        if face_done[f0 as usize] {
            continue;
        }
        deferred.push(hm.first[f0 as usize][0]);
        while let Some(c0) = deferred.pop() {
            if face_done[HalfEdgeMesh::face_of(c0)] {
                continue;
            }
            trace.submeshes += 1;
            tokens.push(OP_BOM);
            let h = hm.he[c0 as usize];
            for v in [h.tip, h.s, h.e] {
                let start = tokens.len() as u32;
                emit_vertex(&mut tokens, v);
                occurrences.push(Occurrence { vertex: v, start, end: start + 3 });
            }
            vertex_done[h.s as usize] = true;
            vertex_done[h.e as usize] = true;
            let mut cur = c0;
            let mut op_pos: Option<u32> = None;
            loop {
                let f = HalfEdgeMesh::face_of(cur);
                face_done[f] = true;
                trace.face_order.push(f as u32);
                if let Some(start) = op_pos {
                    let h = hm.he[cur as usize];
                    let t = hm.he[h.twin as usize];
                    if !(h.s == t.e && h.e == t.s) {
                        hm.flip(f);
                    }
                    let tip = hm.he[cur as usize].tip;
                    emit_vertex(&mut tokens, tip);
                    occurrences.push(Occurrence { vertex: tip, start, end: tokens.len() as u32 });
                }
                let h = hm.he[cur as usize];
                faces_out.push([h.tip, h.s, h.e]);
                let right = hm.he[h.n as usize].twin;
                let left = hm.he[h.p as usize].twin;
                let tip_new = !vertex_done[h.tip as usize];
                vertex_done[h.tip as usize] = true;
                if tip_new && (right == NONE || face_done[HalfEdgeMesh::face_of(right)]) {
                    trace.c_ops_redirected += 1;
                }
                let (op, next) = if tip_new && right != NONE && !face_done[HalfEdgeMesh::face_of(right)] {
                    (FaceOp::L, right)
                } else {
                    let left_done = left == NONE || face_done[HalfEdgeMesh::face_of(left)];
                    let right_done = right == NONE || face_done[HalfEdgeMesh::face_of(right)];
                    match (left_done, right_done) {
                        (true, true) => (FaceOp::End, NONE),
                        (true, false) => (FaceOp::L, right),
                        (false, true) => (FaceOp::R, left),
                        (false, false) => {
                            let (left_first, cuts) = hm.left_loop_shorter(right, left, &face_done);
                            trace.loop_walks_cut += cuts;
                            if left_first {
                                deferred.push(left);
                                (FaceOp::L, right)
                            } else {
                                deferred.push(right);
                                (FaceOp::R, left)
                            }
                        }
                    }
                };
                trace.face_type.push(op);
                match op {
                    FaceOp::End => break,
                    FaceOp::L => tokens.push(OP_L),
                    FaceOp::R => tokens.push(OP_R),
                }
                op_pos = Some(tokens.len() as u32 - 1);
                debug_assert!(next != NONE && !face_done[HalfEdgeMesh::face_of(next)]);
                cur = next;
            }
        }
    }
    let mesh = QuantizedMesh { levels: m.levels, vertices: m.vertices.clone(), faces: faces_out };
    Ok((Encoding { tokens, occurrences, mesh }, trace))
}

impl Tokenizer for EdgeRunner {
    fn name(&self) -> &'static str {
        "edgerunner"
    }
    fn description(&self) -> &'static str {
        "EdgeRunner meto LR_ABSCO: EdgeBreaker-style L/R chains of absolute coordinates (golden 'edgerunner')"
    }
    fn prepare_reference(&self, mesh: &Mesh) -> Result<Prepared, PrepError> {
        edgerunner_reference(mesh)
    }
    /// Module docs. `Encoding::mesh` keeps the input vertex list; its faces are in visit order and
    /// encoded orientation (`[tip, start, end]`).
    fn encode(&self, mesh: &QuantizedMesh) -> Result<Encoding, EncodeError> {
        encode_with_trace(mesh).map(|(e, _)| e)
    }
    /// `BOM` + 9 coordinates = first face `(v0, v1, v2)`; then `L` + 3 → face `(v, v0, v2)`,
    /// `v1 ← v0, v0 ← v`; `R` + 3 → face `(v, v1, v0)`, `v2 ← v0, v0 ← v`. Ids `>= levels + 3` are
    /// invalid; so are coordinates outside a triangle or after a finished face without an op, and
    /// ops before the first complete triangle. Tokens of an interrupted triangle/face (its BOM or op
    /// included) are ignored; an op interrupting a face restarts that face from the same state.
    fn decode(&self, tokens: &[Token], levels: u32) -> Decoded {
        let mut out = Welder::new(levels, tokens.len());
        let (mut invalid, mut ignored) = (0usize, 0usize);
        let mut state: Option<[[u32; 3]; 3]> = None; // (v0, v1, v2) once a triangle exists
        let mut collecting: Option<(Token, Vec<u32>)> = None; // (BOM or op, coordinates so far)
        for &t in tokens {
            if t >= levels.saturating_add(COORD_BASE) {
                invalid += 1;
                continue;
            }
            if t < COORD_BASE {
                if let Some((_, partial)) = collecting.take() {
                    ignored += 1 + partial.len();
                }
                if t == OP_BOM {
                    state = None;
                    collecting = Some((t, Vec::with_capacity(9)));
                } else if state.is_some() {
                    collecting = Some((t, Vec::with_capacity(3)));
                } else {
                    invalid += 1;
                }
                continue;
            }
            let c = t - COORD_BASE;
            let Some((op, partial)) = collecting.as_mut() else {
                invalid += 1;
                continue;
            };
            partial.push(c);
            let vert = |k: usize, p: &[u32]| [p[3 * k], p[3 * k + 1], p[3 * k + 2]];
            if *op == OP_BOM && partial.len() == 9 {
                let tri = [vert(0, partial), vert(1, partial), vert(2, partial)];
                out.face(tri);
                state = Some(tri);
                collecting = None;
            } else if *op != OP_BOM && partial.len() == 3 {
                let v = vert(0, partial);
                let [v0, v1, v2] = state.expect("ops collect only with a triangle");
                if *op == OP_L {
                    out.face([v, v0, v2]);
                    state = Some([v, v0, v2]);
                } else {
                    out.face([v, v1, v0]);
                    state = Some([v, v1, v0]);
                }
                collecting = None;
            }
        }
        if let Some((_, partial)) = collecting {
            ignored += 1 + partial.len();
        }
        Decoded { mesh: out.finish(), invalid_tokens: invalid, ignored_tokens: ignored }
    }
    /// EdgeRunner's loader (`core/provider.py`): BOS 1, meto token t -> t + 3, EOS 2.
    fn model_input_ids(&self, enc: &Encoding) -> Option<Vec<i64>> {
        Some(crate::amt::shifted_model_ids(&enc.tokens, 1, 3, 2))
    }
    fn keeps_orientation(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roundtrip::same_faces;

    fn golden_cube() -> QuantizedMesh {
        let (a, b) = (12, 499);
        QuantizedMesh {
            levels: 512,
            vertices: vec![[a, a, a], [a, a, b], [a, b, a], [a, b, b], [b, a, a], [b, a, b], [b, b, a], [b, b, b]],
            faces: vec![
                [1, 3, 0],
                [4, 1, 0],
                [0, 3, 2],
                [2, 4, 0],
                [1, 7, 3],
                [5, 1, 4],
                [5, 7, 1],
                [3, 7, 2],
                [6, 4, 2],
                [2, 7, 6],
                [6, 5, 4],
                [7, 5, 6],
            ],
        }
    }

    #[test]
    fn cube_matches_golden_trace() {
        let (enc, tr) = encode_with_trace(&golden_cube()).unwrap();
        assert_eq!(tr.face_order, vec![1, 5, 10, 8, 3, 2, 0, 4, 6, 11, 9, 7]);
        assert_eq!(enc.tokens.len(), 4 * 12 + 6);
        assert_eq!(&enc.tokens[..11], &[2, 15, 15, 502, 15, 15, 15, 502, 15, 15, 0]);
        let dec = EdgeRunner.decode(&enc.tokens, 512);
        assert!(same_faces(&enc.mesh, &dec.mesh, true));
        assert!(same_faces(&golden_cube(), &dec.mesh, true), "consistent input keeps its winding");
    }

    #[test]
    fn decoder_survives_garbage() {
        let mut t = vec![0, 5, 2, 3, 3, 3, 9999, 2];
        t.extend([3, 3, 3, 3, 3, 4, 3, 4, 3]);
        t.extend([1, 3, 3]);
        let d = EdgeRunner.decode(&t, 128);
        assert_eq!(d.mesh.faces.len(), 1);
        assert_eq!(d.invalid_tokens, 3); // leading op, coordinate outside a triangle, 9999
        assert_eq!(d.ignored_tokens, 4 + 3); // BOM + 3 coords cut by a BOM; trailing R + 2 coords
    }
}
