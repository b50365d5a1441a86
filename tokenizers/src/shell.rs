//! The shell (patch) traversal shared by Nautilus, its representation ablation and BPT
//! (tokenizers.md §1.2, §4).
//!
//! A shell is a centre vertex `c` plus a ring `r₀ r₁ … r_k`; it covers the faces
//! `(c, r_j, r_{j+1})`. A closed fan repeats its first ring vertex at the end. The walk:
//!
//! * `deg[v]` = number of not yet covered faces that contain `v`;
//! * centre — [`Traversal::Release`]: the corner of the first uncovered face (in face order) with
//!   the largest `deg`, the first corner in stored order on a tie. [`Traversal::Continuous`] (the
//!   paper's Algorithm 1): from the last ring vertex `l` of the previous shell, `L` = the graph
//!   neighbours of `l` with `deg > 0` in ascending index order; the centre is the first `n ∈ L`
//!   that has a graph neighbour `w` with `deg[w] == 1` (whatever its own `deg`), else the first
//!   `n ∈ L` of largest `deg` provided that `deg ≥ 5`; when `L` is empty or the largest `deg` is
//!   below 5 the release rule is used instead (all 30 continuous goldens agree with exactly this);
//! * `S` = the uncovered faces around `c` as `(a, b, face)` with `a < b` the other corners,
//!   sorted; the ring starts at the smallest vertex that occurs once among the `(a, b)` pairs
//!   (an open fan's end), or at `S[0].a` for a closed fan;
//! * the walk repeatedly takes the first unused entry of `S` that contains the last ring vertex
//!   and appends its other corner, until none is left or the ring has `|S| + 1` vertices. Faces
//!   of the fan not reached (other wedges of a boundary or non-manifold vertex) stay for later
//!   shells, where the same vertex may be a centre again;
//! * BPT's `fix_orient`: when `(c, r₀, r₁)` is not a rotation of the stored face with that
//!   vertex set — the last such face in face order when there are duplicates — the ring is
//!   reversed (the face list of the shell with it).
//!
//! Faces with a repeated index cannot be placed in a fan; they are skipped (the reference
//! preprocessing has already removed them).

use mesh::prep::reference::nautilus::{order_mesh, VertexOrder};
use mesh::QuantizedMesh;

use crate::Token;

/// How the next shell centre is chosen (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Traversal {
    /// The released Nautilus / BPT code: always from the first uncovered face.
    Release,
    /// The paper's continuous traversal (golden suffix `nautilus_v1_continuous`).
    Continuous,
}

/// One shell: faces `(centre, ring[j], ring[j+1])`, whose face ids are `faces[j]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Shell {
    pub centre: u32,
    pub ring: Vec<u32>,
    /// Ids (into the mesh's face list) of the faces this shell covers, in ring order.
    pub faces: Vec<u32>,
}

/// Compressed-sparse-row lists: `items[start[v]..start[v + 1]]` belong to `v`.
struct Csr {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Csr {
    fn of(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.items[self.start[v] as usize..self.start[v + 1] as usize]
    }

    /// Builds from `(owner, item)` pairs by counting sort; items of one owner keep input order.
    fn from_pairs(n: usize, pairs: &[(u32, u32)]) -> Csr {
        let mut start = vec![0u32; n + 1];
        for &(v, _) in pairs {
            start[v as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; pairs.len()];
        for &(v, x) in pairs {
            items[fill[v as usize] as usize] = x;
            fill[v as usize] += 1;
        }
        Csr { start, items }
    }
}

fn is_proper(f: &[u32; 3]) -> bool {
    f[0] != f[1] && f[1] != f[2] && f[0] != f[2]
}

/// Splits the faces of `m` into shells (module docs). Contract: every face with three distinct
/// indices is covered by exactly one shell (in order of the returned list); faces with a repeated
/// index are in none. Deterministic. Face indices must be in range (`encode` checks this first).
pub fn shells(m: &QuantizedMesh, traversal: Traversal, fix_orient: bool) -> Vec<Shell> {
    let n = m.vertices.len();
    let faces = &m.faces;
    let mut visited: Vec<bool> = faces.iter().map(|f| !is_proper(f)).collect();
    let mut remaining = visited.iter().filter(|v| !**v).count();

    let mut incidence = Vec::with_capacity(3 * faces.len());
    let mut deg = vec![0u32; n];
    for (fi, f) in faces.iter().enumerate() {
        if is_proper(f) {
            for &v in f {
                incidence.push((v, fi as u32));
                deg[v as usize] += 1;
            }
        }
    }
    let incident = Csr::from_pairs(n, &incidence);
    let mut out = Vec::new();
    let mut cursor = 0usize;
    let mut next_centre: Option<u32> = None;
    // Scratch buffers reused across shells.
    let mut fan: Vec<(u32, u32, u32)> = Vec::new();
    let mut ends: Vec<u32> = Vec::new();
    let mut by_vertex: Vec<(u32, u32)> = Vec::new();
    let mut used: Vec<bool> = Vec::new();
    let mut run_cursor: Vec<u32> = Vec::new();
    let mut neighbours: Vec<u32> = Vec::new();

    while remaining > 0 {
        let centre = match next_centre.take() {
            Some(c) => c,
            None => {
                while visited[cursor] {
                    cursor += 1;
                }
                let f = faces[cursor];
                let mut best = f[0];
                for &v in &f[1..] {
                    if deg[v as usize] > deg[best as usize] {
                        best = v;
                    }
                }
                best
            }
        };

        fan.clear();
        for &fi in incident.of(centre) {
            if !visited[fi as usize] {
                let f = faces[fi as usize];
                let k = f.iter().position(|&v| v == centre).unwrap_or(0);
                let (a, b) = (f[(k + 1) % 3], f[(k + 2) % 3]);
                fan.push((a.min(b), a.max(b), fi));
            }
        }
        fan.sort_unstable();

        ends.clear();
        for &(a, b, _) in &fan {
            ends.push(a);
            ends.push(b);
        }
        ends.sort_unstable();
        let mut start = None;
        let mut i = 0;
        while i < ends.len() {
            let mut j = i + 1;
            while j < ends.len() && ends[j] == ends[i] {
                j += 1;
            }
            if j - i == 1 {
                start = Some(ends[i]); // ascending scan: the first single is the smallest
                break;
            }
            i = j;
        }
        let start = start.unwrap_or(fan[0].0);

        used.clear();
        used.resize(fan.len(), false);
        // Sized for the whole fan (the ring has at most one vertex more): no regrowth per step.
        let mut ring = Vec::with_capacity(fan.len() + 1);
        ring.push(start);
        let mut shell_faces = Vec::with_capacity(fan.len());
        if fan.len() <= SMALL_FAN {
            walk_scan(&fan, &mut ring, &mut shell_faces, &mut used);
        } else {
            walk_indexed(&fan, &mut ring, &mut shell_faces, &mut used, &mut by_vertex, &mut run_cursor);
        }

        for &fi in &shell_faces {
            visited[fi as usize] = true;
            remaining -= 1;
            for v in faces[fi as usize] {
                deg[v as usize] -= 1;
            }
        }

        if fix_orient && !is_rotation_of([centre, ring[0], ring[1]], orientation_face(faces, &incident, centre, shell_faces[0])) {
            ring.reverse();
            shell_faces.reverse();
        }

        if traversal == Traversal::Continuous {
            let last = *ring.last().unwrap_or(&centre);
            next_centre = continuous_next_centre(faces, &incident, &deg, last, &mut neighbours);
        }
        out.push(Shell { centre, ring, faces: shell_faces });
    }
    out
}

/// Fans up to this many edges are walked by [`walk_scan`], larger ones by [`walk_indexed`].
const SMALL_FAN: usize = 16;

/// The fan walk of [`shells`]: from the ring's last vertex (`ring` holds the start), each step
/// takes the first unused edge of `fan` (in fan order) at that vertex, appends its other end to
/// `ring` and its face to `shell_faces`, until no unused edge is at the last vertex. This version
/// scans the fan per step: cheaper than an index for the few edges of a typical fan.
fn walk_scan(fan: &[(u32, u32, u32)], ring: &mut Vec<u32>, shell_faces: &mut Vec<u32>, used: &mut [bool]) {
    while let Some(&x) = ring.last() {
        let Some(idx) = (0..fan.len()).find(|&i| !used[i] && (fan[i].0 == x || fan[i].1 == x)) else { break };
        used[idx] = true;
        let (a, b, fi) = fan[idx];
        ring.push(if a == x { b } else { a });
        shell_faces.push(fi);
    }
}

/// [`walk_scan`]'s walk through an index, linear in the fan for large fans: the fan's edges by
/// endpoint, `(vertex, fan index)` sorted, so each step finds the first unused edge at the ring's
/// last vertex by a binary search. Same picks.
fn walk_indexed(
    fan: &[(u32, u32, u32)],
    ring: &mut Vec<u32>,
    shell_faces: &mut Vec<u32>,
    used: &mut [bool],
    by_vertex: &mut Vec<(u32, u32)>,
    run_cursor: &mut Vec<u32>,
) {
    by_vertex.clear();
    for (idx, &(a, b, _)) in fan.iter().enumerate() {
        by_vertex.push((a, idx as u32));
        by_vertex.push((b, idx as u32));
    }
    by_vertex.sort_unstable();
    // Per run of `by_vertex` (the entries of one vertex), the position before which every entry is
    // used: entries only ever become used, so advancing it past used ones is permanent and the walk
    // is linear in the fan even when one edge carries 100k duplicate faces (scanning each run from
    // its start made that quadratic). Same pick as scanning.
    run_cursor.clear();
    run_cursor.extend(0..by_vertex.len() as u32);
    while let Some(&x) = ring.last() {
        let lo = by_vertex.partition_point(|&(v, _)| v < x);
        let mut p = run_cursor.get(lo).map_or(lo, |&c| c as usize);
        while p < by_vertex.len() && by_vertex[p].0 == x && used[by_vertex[p].1 as usize] {
            p += 1;
        }
        if lo < run_cursor.len() {
            run_cursor[lo] = p as u32;
        }
        let next = (p < by_vertex.len() && by_vertex[p].0 == x).then(|| by_vertex[p].1 as usize);
        let Some(idx) = next else { break };
        used[idx] = true;
        let (a, b, fi) = fan[idx];
        ring.push(if a == x { b } else { a });
        shell_faces.push(fi);
    }
}

/// The continuous rule of the module docs. Graph neighbours are read off the incident faces
/// (covered or not) on demand, which is cheaper than building the whole vertex graph.
fn continuous_next_centre(faces: &[[u32; 3]], incident: &Csr, deg: &[u32], last: u32, live: &mut Vec<u32>) -> Option<u32> {
    live.clear();
    for &fi in incident.of(last) {
        live.extend(faces[fi as usize].iter().copied().filter(|&w| w != last && deg[w as usize] > 0));
    }
    live.sort_unstable();
    live.dedup();
    // A neighbour next to an almost finished vertex wins regardless of its own degree; only the
    // highest-degree pick is subject to the `deg >= 5` threshold (checked on all goldens).
    let near_done = |n: u32| {
        incident.of(n).iter().any(|&fi| faces[fi as usize].iter().any(|&w| w != n && deg[w as usize] == 1))
    };
    if let Some(&n) = live.iter().find(|&&n| near_done(n)) {
        return Some(n);
    }
    let mut best: Option<u32> = None;
    for &n in live.iter() {
        if best.is_none_or(|b| deg[n as usize] > deg[b as usize]) {
            best = Some(n);
        }
    }
    best.filter(|&c| deg[c as usize] >= 5)
}

/// The face BPT checks orientation against: the *last* face (highest id) with the same vertex
/// set as face `fi` — the reference looks faces up in a table keyed by vertex set, where later
/// duplicates overwrite earlier ones. Matters for double-sided (duplicate, opposite) faces.
fn orientation_face(faces: &[[u32; 3]], incident: &Csr, centre: u32, fi: u32) -> [u32; 3] {
    let mut key = faces[fi as usize];
    key.sort_unstable();
    let mut best = fi;
    for &g in incident.of(centre) {
        let mut k = faces[g as usize];
        k.sort_unstable();
        if k == key && g > best {
            best = g;
        }
    }
    faces[best as usize]
}

fn is_rotation_of(t: [u32; 3], f: [u32; 3]) -> bool {
    (0..3).any(|k| t == [f[k], f[(k + 1) % 3], f[(k + 2) % 3]])
}

/// [`SharedSteps`](crate::SharedSteps) of the tokenizers on Nautilus's reference pipeline
/// ([`nautilus_reference`](mesh::prep::reference::nautilus::nautilus_reference)) and order.
pub(crate) const NAUTILUS_STEPS: crate::SharedSteps =
    crate::SharedSteps { reference: Some("nautilus_reference"), encode_order: Some(VertexOrder::Yxz) };
/// [`SharedSteps`](crate::SharedSteps) of BPT
/// ([`bpt_reference`](mesh::prep::reference::nautilus::bpt_reference), block-first order).
pub(crate) const BPT_STEPS: crate::SharedSteps =
    crate::SharedSteps { reference: Some("bpt_reference"), encode_order: Some(VertexOrder::BlockFirstYxz) };

/// The mesh a Nautilus-family encoder (`nautilus*`, `bpt`) serialises: `mesh` checked by
/// [`check_grid`] and put in the reference order `order` (identity on `prepare_reference`
/// output). Errors: [`check_grid`]'s, or `Empty` when no face survives the ordering.
pub(crate) fn ordered_for_encoding(m: &QuantizedMesh, order: VertexOrder) -> Result<QuantizedMesh, crate::EncodeError> {
    check_grid(m)?;
    let (ordered, _) = order_mesh(m, order);
    if ordered.faces.is_empty() {
        return Err(crate::EncodeError::Empty);
    }
    Ok(ordered)
}

/// A token sequence being written together with its vertex occurrences: each [`emit`] appends one
/// vertex's tokens and the [`Occurrence`] spanning them.
///
/// [`emit`]: Emitter::emit
/// [`Occurrence`]: crate::Occurrence
pub(crate) struct Emitter {
    tokens: Vec<Token>,
    occurrences: Vec<crate::Occurrence>,
}

impl Emitter {
    /// An empty sequence with room for `tokens` tokens and `occurrences` occurrences.
    pub(crate) fn with_capacity(tokens: usize, occurrences: usize) -> Self {
        Emitter { tokens: Vec::with_capacity(tokens), occurrences: Vec::with_capacity(occurrences) }
    }

    /// Appends `toks` as one occurrence of `vertex`.
    pub(crate) fn emit(&mut self, vertex: u32, toks: &[Token]) {
        let start = self.tokens.len() as u32;
        self.tokens.extend_from_slice(toks);
        self.occurrences.push(crate::Occurrence { vertex, start, end: self.tokens.len() as u32 });
    }

    /// The finished encoding of `mesh` (the mesh the occurrences index).
    pub(crate) fn finish(self, mesh: QuantizedMesh) -> crate::Encoding {
        crate::Encoding { tokens: self.tokens, occurrences: self.occurrences, mesh }
    }
}

/// Serialises the shells of `ordered` in a two-level coding where each vertex is a
/// `(register, local)` token pair (`split`) and the register is left out when it equals the
/// previous one within the shell — Nautilus's u/v and BPT's block/offset. Each shell's centre
/// spells both tokens, its register marked by `mark_centre(shell index, register)`; the ring's
/// comparison register starts at the centre's raw register when `fix_centre_u_quirk`, otherwise
/// at the marked token (the references' quirk: the first ring vertex always re-emits its register).
pub(crate) fn encode_register_shells(
    ordered: QuantizedMesh,
    shells: &[Shell],
    split: impl Fn([u32; 3]) -> (Token, Token),
    mark_centre: impl Fn(usize, Token) -> Token,
    fix_centre_u_quirk: bool,
) -> crate::Encoding {
    let mut out = Emitter::with_capacity(ordered.faces.len(), ordered.faces.len() * 2);
    for (i, shell) in shells.iter().enumerate() {
        let (cr, cl) = split(ordered.vertices[shell.centre as usize]);
        let marked = mark_centre(i, cr);
        out.emit(shell.centre, &[marked, cl]);
        let mut prev = if fix_centre_u_quirk { cr } else { marked };
        for &r in &shell.ring {
            let (reg, local) = split(ordered.vertices[r as usize]);
            if reg == prev {
                out.emit(r, &[local]);
            } else {
                out.emit(r, &[reg, local]);
                prev = reg;
            }
        }
    }
    out.finish(ordered)
}

/// Checks what every shell scheme needs of its input: a 128-level grid, coordinates on it and
/// face indices in range.
pub(crate) fn check_grid(m: &QuantizedMesh) -> Result<(), crate::EncodeError> {
    check_grid_levels(m, crate::coords::LEVELS)
}

/// [`check_grid`] for a scheme defined on `levels` levels (DeepMesh: 512).
pub(crate) fn check_grid_levels(m: &QuantizedMesh, levels: u32) -> Result<(), crate::EncodeError> {
    use crate::EncodeError;
    if m.levels != levels {
        return Err(EncodeError::Levels { got: m.levels, need: levels.to_string() });
    }
    if let Some(i) = m.vertices.iter().position(|q| q.iter().any(|&c| c >= m.levels)) {
        return Err(EncodeError::Other(format!("vertex {i} lies outside the {}-level grid", m.levels)));
    }
    let n = m.vertices.len() as u64;
    if let Some(i) = m.faces.iter().position(|f| f.iter().any(|&v| v as u64 >= n)) {
        return Err(EncodeError::Other(format!("face {i} references a vertex out of range")));
    }
    Ok(())
}

/// Assembles decoded fans into a welded triangle list, shared by the shell decoders.
///
/// Accounting: every valid token a decoder feeds in is attributed to the current shell; a shell
/// that yields no face has all its tokens counted as ignored, a face-yielding shell only its
/// explicitly dangling tokens. A fan triangle with two equal corners (garbage can spell one) is
/// dropped and counted as one invalid token (the vertex token that closed it).
pub(crate) struct FanDecoder {
    mesh: QuantizedMesh,
    index: mesh::fasthash::FastMap<[u32; 3], u32>,
    open: bool,
    centre: Option<[u32; 3]>,
    prev: Option<[u32; 3]>,
    /// The welded ids of `centre` and `prev` once looked up: every face of a fan repeats both,
    /// and welding is idempotent, so only the first lookup of each can add a vertex.
    centre_id: Option<u32>,
    prev_id: Option<u32>,
    shell_tokens: usize,
    shell_dangling: usize,
    shell_faces: usize,
    pub invalid: usize,
    pub ignored: usize,
}

impl FanDecoder {
    /// A decoder for `tokens` tokens, with room for a third as many vertices (as
    /// [`crate::amt::Welder::new`]).
    pub(crate) fn new(levels: u32, tokens: usize) -> Self {
        let vertices = tokens / 3;
        FanDecoder {
            mesh: QuantizedMesh { levels, vertices: Vec::with_capacity(vertices), faces: Vec::new() },
            index: mesh::fasthash::FastMap::with_capacity_and_hasher(vertices, Default::default()),
            open: false,
            centre: None,
            prev: None,
            centre_id: None,
            prev_id: None,
            shell_tokens: 0,
            shell_dangling: 0,
            shell_faces: 0,
            invalid: 0,
            ignored: 0,
        }
    }

    /// Whether a shell has been started.
    pub(crate) fn is_open(&self) -> bool {
        self.open
    }

    /// Closes the current shell (if any) and opens a new one whose first vertex is its centre.
    pub(crate) fn start_shell(&mut self) {
        self.close();
        self.open = true;
    }

    fn close(&mut self) {
        if self.open {
            self.ignored += if self.shell_faces == 0 { self.shell_tokens } else { self.shell_dangling };
        }
        self.open = false;
        self.centre = None;
        self.prev = None;
        self.centre_id = None;
        self.prev_id = None;
        self.shell_tokens = 0;
        self.shell_dangling = 0;
        self.shell_faces = 0;
    }

    /// Attributes `n` valid tokens to the current shell.
    pub(crate) fn tokens(&mut self, n: usize) {
        self.shell_tokens += n;
    }

    /// Marks `n` of the current shell's tokens as having produced nothing (e.g. a u overridden
    /// before any v used it).
    pub(crate) fn dangling(&mut self, n: usize) {
        self.shell_dangling += n;
    }

    /// Feeds the next vertex of the current shell: the centre first, then ring vertices.
    pub(crate) fn vertex(&mut self, q: [u32; 3]) {
        let Some(c) = self.centre else {
            self.centre = Some(q);
            return;
        };
        let mut q_id = None;
        if let Some(p) = self.prev {
            if c == p || p == q || c == q {
                self.invalid += 1;
                self.shell_tokens = self.shell_tokens.saturating_sub(1);
            } else {
                // Welded in the order c, p, q, as looking up all three would.
                let c_id = match self.centre_id {
                    Some(id) => id,
                    None => self.weld(c),
                };
                self.centre_id = Some(c_id);
                let p_id = match self.prev_id {
                    Some(id) => id,
                    None => self.weld(p),
                };
                let id = self.weld(q);
                self.mesh.faces.push([c_id, p_id, id]);
                self.shell_faces += 1;
                q_id = Some(id);
            }
        }
        self.prev = Some(q);
        self.prev_id = q_id;
    }

    fn weld(&mut self, q: [u32; 3]) -> u32 {
        let next = self.mesh.vertices.len() as u32;
        let id = *self.index.entry(q).or_insert(next);
        if id == next {
            self.mesh.vertices.push(q);
        }
        id
    }

    pub(crate) fn finish(mut self) -> crate::Decoded {
        self.close();
        crate::Decoded { mesh: self.mesh, invalid_tokens: self.invalid, ignored_tokens: self.ignored }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn qm(faces: &[[u32; 3]]) -> QuantizedMesh {
        let n = faces.iter().flatten().max().map_or(0, |&m| m + 1);
        QuantizedMesh { levels: 128, vertices: (0..n).map(|i| [i, 0, 0]).collect(), faces: faces.to_vec() }
    }

    proptest::proptest! {
        /// The two fan walks pick the same edges, on fans with repeated edges (duplicate faces)
        /// and several components, up to and past [`SMALL_FAN`].
        #[test]
        fn fan_walks_agree(edges in proptest::collection::vec((0u32..8, 0u32..8), 1..40), start in 0u32..8) {
            let mut fan: Vec<(u32, u32, u32)> = edges
                .iter()
                .filter(|(a, b)| a != b)
                .enumerate()
                .map(|(i, &(a, b))| (a.min(b), a.max(b), i as u32))
                .collect();
            fan.sort_unstable();
            let walk = |indexed: bool| {
                let (mut ring, mut faces, mut used) = (vec![start], Vec::new(), vec![false; fan.len()]);
                if indexed {
                    walk_indexed(&fan, &mut ring, &mut faces, &mut used, &mut Vec::new(), &mut Vec::new());
                } else {
                    walk_scan(&fan, &mut ring, &mut faces, &mut used);
                }
                (ring, faces)
            };
            proptest::prop_assert_eq!(walk(false), walk(true));
        }
    }

    #[test]
    fn cube_release_shells_match_golden() {
        let m = qm(&[[0, 2, 1], [0, 1, 5], [0, 4, 2], [0, 5, 4], [1, 2, 3], [1, 3, 7], [1, 7, 5], [2, 6, 3], [2, 4, 6], [3, 6, 7], [4, 5, 7], [4, 7, 6]]);
        let s = shells(&m, Traversal::Release, false);
        let got: Vec<(u32, Vec<u32>)> = s.iter().map(|s| (s.centre, s.ring.clone())).collect();
        assert_eq!(got, vec![(2, vec![0, 1, 3, 6, 4, 0]), (5, vec![0, 1, 7, 4, 0]), (7, vec![1, 3, 6, 4])]);
    }

    #[test]
    fn every_face_covered_once_even_non_manifold() {
        // three faces on edge 0-1, a duplicate face and an isolated face
        let m = qm(&[[0, 1, 2], [0, 1, 3], [1, 0, 4], [0, 1, 2], [5, 6, 7], [2, 2, 3]]);
        for t in [Traversal::Release, Traversal::Continuous] {
            for fix in [false, true] {
                let s = shells(&m, t, fix);
                let mut covered: Vec<u32> = s.iter().flat_map(|s| s.faces.clone()).collect();
                covered.sort_unstable();
                assert_eq!(covered, vec![0, 1, 2, 3, 4]);
                for sh in &s {
                    assert_eq!(sh.ring.len(), sh.faces.len() + 1);
                }
            }
        }
    }
}
