//! Sequence metrics on a [`tokenizers::Encoding`]: compression ratio, local ratio (with the six
//! variants of tokenizers.md §5.2), token budgets and the locality profile. Pure functions.
//!
//! Local ratio, exactly as the golden `local_ratio_variants` are computed (reproduced to ~1e-14 on
//! every golden of every pipeline): for a vertex occurrence at position `p` — its *first* token in
//! token units (for EdgeRunner that is the op token in front of the coordinates), its index among
//! occurrences in vertex-slot units — a 1-ring neighbour `n` of the vertex counts when some
//! occurrence of `n` *starts* in `[p − window, p)` (lower bound inclusive, upper exclusive; an
//! occurrence starting at `p` itself cannot be a neighbour's). The vertex's score is
//! `counted / degree`; self-loops from collapsed faces are not neighbours and vertices of degree 0
//! are skipped. Averaging: over every occurrence (`*_occ`), over the first occurrence of each vertex
//! (`*_first`), or per vertex over the union of neighbours counted at any of its occurrences
//! (`*_uniq`); each is a per-mesh mean (corpus figures are means of per-mesh values).
//! Neighbourhoods come from the encoded mesh's faces.

use serde::{Deserialize, Serialize};
use tokenizers::{Encoding, Occurrence};

/// Default local-ratio window (tokens or vertex slots).
pub const DEFAULT_WINDOW: u32 = 100;

/// `tokens / (9 · faces)`: tokens per face relative to the naive 9 coordinates per face.
/// `None` when `faces == 0`.
pub fn compression_ratio(tokens: usize, faces: usize) -> Option<f64> {
    (faces > 0).then(|| tokens as f64 / (9.0 * faces as f64))
}

/// Both labelled compression figures of one mesh.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompressionRatios {
    /// `tokens / (9 · N_encoded)`, N = faces the tokenizer actually encoded (the references' own figure).
    pub compression_ratio: f64,
    /// `tokens / (9 · N_input)`, N = faces of the mesh as loaded (what the paper's Table 1 most likely used).
    pub compression_ratio_input: f64,
}

/// Both compression figures of `enc`; `faces_input` is the face count before preprocessing
/// ([`mesh::prep::Prepared::faces_input`]). `None` when either face count is zero.
pub fn compression_ratios(enc: &Encoding, faces_input: usize) -> Option<CompressionRatios> {
    Some(CompressionRatios {
        compression_ratio: compression_ratio(enc.tokens.len(), enc.faces_encoded())?,
        compression_ratio_input: compression_ratio(enc.tokens.len(), faces_input)?,
    })
}

/// What a local-ratio window counts in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum WindowUnit {
    /// Token positions (separators and op tokens count). The recommended unit.
    #[default]
    Tokens,
    /// Vertex occurrences (slot `k` = the k-th occurrence).
    VertexSlots,
}

/// How per-occurrence scores become one number per mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Averaging {
    /// Mean over every occurrence, revisits included (`*_occ`, the recommended definition).
    #[default]
    PerOccurrence,
    /// Mean over vertices of the score at their first occurrence (`*_first`).
    FirstOccurrence,
    /// Mean over vertices of (neighbours counted at any occurrence) / degree (`*_uniq`).
    PerVertexUnion,
}

/// Local-ratio options; the default is the recommended `tok_occ` with a window of 100.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LocalRatioOptions {
    pub window: u32,
    pub unit: WindowUnit,
    pub averaging: Averaging,
}

impl Default for LocalRatioOptions {
    fn default() -> Self {
        LocalRatioOptions { window: DEFAULT_WINDOW, unit: WindowUnit::Tokens, averaging: Averaging::PerOccurrence }
    }
}

/// The six golden variants (`local_ratio_variants`) of one mesh.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalRatioVariants {
    pub tok_occ: f64,
    pub tok_first: f64,
    pub tok_uniq: f64,
    pub vtx_occ: f64,
    pub vtx_first: f64,
    pub vtx_uniq: f64,
}

/// 1-ring of every vertex of a face list: sorted, deduplicated neighbour ids, the vertex itself
/// excluded. Stored compactly: neighbours of `v` are `list[offsets[v]..offsets[v + 1]]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OneRing {
    pub offsets: Vec<usize>,
    pub list: Vec<u32>,
}

impl OneRing {
    /// Builds the 1-ring over `n_vertices` vertices (ids in faces must be `< n_vertices`).
    pub fn new(faces: &[[u32; 3]], n_vertices: usize) -> Self {
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(faces.len() * 6);
        for f in faces {
            for i in 0..3 {
                for j in 0..3 {
                    if f[i] != f[j] {
                        pairs.push((f[i], f[j]));
                    }
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut offsets = vec![0usize; n_vertices + 1];
        for &(a, _) in &pairs {
            offsets[a as usize + 1] += 1;
        }
        for v in 0..n_vertices {
            offsets[v + 1] += offsets[v];
        }
        OneRing { offsets, list: pairs.into_iter().map(|(_, b)| b).collect() }
    }
    /// Neighbours of `v`.
    pub fn of(&self, v: u32) -> &[u32] {
        &self.list[self.offsets[v as usize]..self.offsets[v as usize + 1]]
    }
}

/// Positions of every vertex's occurrences (ascending), in the chosen unit.
fn positions_by_vertex(occ: &[Occurrence], n_vertices: usize, unit: WindowUnit) -> (Vec<u32>, Vec<Vec<u32>>) {
    let pos: Vec<u32> = occ
        .iter()
        .enumerate()
        .map(|(k, o)| match unit {
            WindowUnit::Tokens => o.start,
            WindowUnit::VertexSlots => k as u32,
        })
        .collect();
    let mut by_vertex = vec![Vec::new(); n_vertices];
    for (k, o) in occ.iter().enumerate() {
        by_vertex[o.vertex as usize].push(pos[k]);
    }
    for v in &mut by_vertex {
        v.sort_unstable();
    }
    (pos, by_vertex)
}

/// Local ratio from raw parts: `occurrences` in sequence order (vertex ids `< n_vertices`), and
/// the faces whose 1-ring defines neighbourhoods. Module docs give the definition. `None` when no
/// occurrence belongs to a vertex with neighbours.
pub fn local_ratio_of(occurrences: &[Occurrence], faces: &[[u32; 3]], n_vertices: usize, opts: &LocalRatioOptions) -> Option<f64> {
    let ring = OneRing::new(faces, n_vertices);
    local_ratio_with_ring(occurrences, &ring, opts)
}

fn local_ratio_with_ring(occurrences: &[Occurrence], ring: &OneRing, opts: &LocalRatioOptions) -> Option<f64> {
    let n_vertices = ring.offsets.len() - 1;
    let (pos, by_vertex) = positions_by_vertex(occurrences, n_vertices, opts.unit);
    let mut found = vec![false; ring.list.len()];
    let mut seen = vec![false; n_vertices];
    let (mut sum, mut count) = (0.0f64, 0usize);
    for (k, o) in occurrences.iter().enumerate() {
        let v = o.vertex;
        let nbrs = ring.of(v);
        if nbrs.is_empty() {
            continue;
        }
        let p = pos[k];
        let lo = p.saturating_sub(opts.window);
        let base = ring.offsets[v as usize];
        let mut hits = 0usize;
        for (i, &n) in nbrs.iter().enumerate() {
            let ps = &by_vertex[n as usize];
            let first_at_or_after_lo = ps.partition_point(|&q| q < lo);
            if ps.get(first_at_or_after_lo).is_some_and(|&q| q < p) {
                hits += 1;
                found[base + i] = true;
            }
        }
        let score = hits as f64 / nbrs.len() as f64;
        match opts.averaging {
            Averaging::PerOccurrence => {
                sum += score;
                count += 1;
            }
            Averaging::FirstOccurrence => {
                if !seen[v as usize] {
                    seen[v as usize] = true;
                    sum += score;
                    count += 1;
                }
            }
            Averaging::PerVertexUnion => seen[v as usize] = true,
        }
    }
    if opts.averaging == Averaging::PerVertexUnion {
        for (v, _) in seen.iter().enumerate().filter(|(_, &s)| s) {
            let r = ring.offsets[v]..ring.offsets[v + 1];
            let n = r.len();
            sum += found[r].iter().filter(|&&f| f).count() as f64 / n as f64;
            count += 1;
        }
    }
    (count > 0).then(|| sum / count as f64)
}

/// Local ratio of an encoding (module docs), neighbourhoods from `enc.mesh`.
pub fn local_ratio(enc: &Encoding, opts: &LocalRatioOptions) -> Option<f64> {
    local_ratio_of(&enc.occurrences, &enc.mesh.faces, enc.mesh.vertices.len(), opts)
}

/// All six golden variants from raw parts (see [`local_ratio_of`]); `None` as there.
pub fn local_ratio_variants_of(occurrences: &[Occurrence], faces: &[[u32; 3]], n_vertices: usize, window: u32) -> Option<LocalRatioVariants> {
    let ring = OneRing::new(faces, n_vertices);
    let f = |unit, averaging| local_ratio_with_ring(occurrences, &ring, &LocalRatioOptions { window, unit, averaging });
    use Averaging::*;
    use WindowUnit::*;
    Some(LocalRatioVariants {
        tok_occ: f(Tokens, PerOccurrence)?,
        tok_first: f(Tokens, FirstOccurrence)?,
        tok_uniq: f(Tokens, PerVertexUnion)?,
        vtx_occ: f(VertexSlots, PerOccurrence)?,
        vtx_first: f(VertexSlots, FirstOccurrence)?,
        vtx_uniq: f(VertexSlots, PerVertexUnion)?,
    })
}

/// All six golden variants of an encoding.
pub fn local_ratio_variants(enc: &Encoding, window: u32) -> Option<LocalRatioVariants> {
    local_ratio_variants_of(&enc.occurrences, &enc.mesh.faces, enc.mesh.vertices.len(), window)
}

/// Local ratio (`tok_occ`, token window `window`) with vertices identified by their **grid
/// coordinates** instead of their ids, as the golden generator reads a sequence: every occurrence
/// is credited to the lowest vertex id of `enc.mesh` at its grid point, while the 1-rings stay
/// those of the true faces (so a vertex that shares its grid point with a lower one is never seen
/// to occur, and its neighbours miss it). It differs from [`local_ratio`] only where distinct
/// vertices share a grid point (EdgeRunner's 512 bins on 476 corpus meshes, MeshXL's unwelded
/// corners). EdgeRunner's original-code figure on the shared corpus, 0.5646, is this reading
/// (the golden `local_ratio_variants` are reproduced with it); the id reading gives 0.5687.
/// `None` as for [`local_ratio`].
pub fn local_ratio_coord(enc: &Encoding, window: u32) -> Option<f64> {
    local_ratio_coord_with(enc, window, &Ring::of_mesh(&enc.mesh))
}

/// [`local_ratio_coord`] with the 1-rings of `enc.mesh` already built (`ring` must be
/// [`Ring::of_mesh`]`(&enc.mesh)`): a corpus run builds them once for this and
/// [`sequence_locality_with`]. The ids' rings serve the grid-point reading too: the occurrences
/// are mapped to the lowest id at their point, and that id's ring is read.
pub fn local_ratio_coord_with(enc: &Encoding, window: u32, ring: &Ring) -> Option<f64> {
    let verts = &enc.mesh.vertices;
    debug_assert_eq!(ring.offsets.len(), verts.len() + 1, "rings of another mesh");
    let canon = lowest_id_per_grid_point(verts);
    let occ: Vec<Occurrence> = enc.occurrences.iter().map(|o| Occurrence { vertex: canon[o.vertex as usize], ..*o }).collect();
    if starts_increase(&occ) {
        return streaming_tok_occ(&occ, ring, window);
    }
    local_ratio_of(&occ, &enc.mesh.faces, verts.len(), &LocalRatioOptions { window, ..LocalRatioOptions::default() })
}

/// Per vertex, the lowest vertex id at its grid point.
fn lowest_id_per_grid_point(verts: &[[u32; 3]]) -> Vec<u32> {
    let mut canon = vec![0u32; verts.len()];
    // Grid point and id packed into one u64 (10 bits per coordinate, the 512-level grids) sort
    // several times faster than tuples, in the same order; wider grids take the tuple sort.
    if verts.len() <= u32::MAX as usize && verts.iter().flatten().all(|&c| c < 1 << 10) {
        let pack = |[x, y, z]: [u32; 3]| (x as u64) << 20 | (y as u64) << 10 | z as u64;
        let mut keys: Vec<u64> = verts.iter().enumerate().map(|(i, &v)| pack(v) << 32 | i as u64).collect();
        keys.sort_unstable();
        let mut first = (u64::MAX, 0u32);
        for k in keys {
            let (point, i) = (k >> 32, k as u32);
            if point != first.0 {
                first = (point, i);
            }
            canon[i as usize] = first.1;
        }
        return canon;
    }
    let mut order: Vec<u32> = (0..verts.len() as u32).collect();
    order.sort_unstable_by_key(|&i| (verts[i as usize], i));
    let mut first = 0u32;
    for (k, &i) in order.iter().enumerate() {
        if k == 0 || verts[i as usize] != verts[order[k - 1] as usize] {
            first = i;
        }
        canon[i as usize] = first;
    }
    canon
}

/// `tok_occ` ([`local_ratio_of`] with the default options and `window`) when occurrence starts
/// strictly increase: as [`streaming_locality`], the latest earlier occurrence of a neighbour is
/// the last one seen. Same hits, same additions in the same order.
fn streaming_tok_occ(occ: &[Occurrence], ring: &Ring, window: u32) -> Option<f64> {
    let mut last = vec![NONE; ring.offsets.len() - 1];
    let (mut sum, mut count) = (0.0f64, 0usize);
    for o in occ {
        let nbrs = ring.of(o.vertex);
        let p = o.start;
        let lo = p.saturating_sub(window);
        last[o.vertex as usize] = p;
        if nbrs.is_empty() {
            continue;
        }
        // `last` of a neighbour is never `p` itself (a vertex is not its own neighbour).
        let hits = nbrs.iter().filter(|&&nb| last[nb as usize] != NONE && last[nb as usize] >= lo).count();
        sum += hits as f64 / nbrs.len() as f64;
        count += 1;
    }
    (count > 0).then(|| sum / count as f64)
}

/// Whether no two vertices of `m` share a grid point (then [`local_ratio_coord`] equals
/// [`local_ratio`]'s `tok_occ` exactly).
pub fn grid_points_unique(m: &mesh::QuantizedMesh) -> bool {
    // On a 128-level grid (every coordinate below 2^7) a point is 21 bits: one bit per grid point
    // in a reused table answers without sorting.
    if m.vertices.iter().flatten().all(|&c| c < 1 << 7) {
        return GRID_SEEN.with(|t| {
            let mut seen = t.borrow_mut();
            seen.resize(1 << 15, 0);
            let bit = |&[x, y, z]: &[u32; 3]| {
                let p = (x << 14 | y << 7 | z) as usize;
                (p >> 6, 1u64 << (p & 63))
            };
            let mut unique = true;
            let mut marked = 0;
            for v in &m.vertices {
                let (w, b) = bit(v);
                if seen[w] & b != 0 {
                    unique = false;
                    break;
                }
                seen[w] |= b;
                marked += 1;
            }
            // Leave the table clear for the next mesh: unset exactly the bits set here.
            for v in &m.vertices[..marked] {
                let (w, b) = bit(v);
                seen[w] &= !b;
            }
            unique
        });
    }
    // Packed into one u64 (21 bits per coordinate) when every coordinate fits, which sorts faster.
    if m.vertices.iter().flatten().all(|&c| c < 1 << 21) {
        let mut v: Vec<u64> = m.vertices.iter().map(|&[x, y, z]| (x as u64) << 42 | (y as u64) << 21 | z as u64).collect();
        v.sort_unstable();
        return v.windows(2).all(|w| w[0] != w[1]);
    }
    let mut v = m.vertices.clone();
    v.sort_unstable();
    v.windows(2).all(|w| w[0] != w[1])
}

thread_local! {
    /// [`grid_points_unique`]'s bit per 128-grid point (256 KiB), all clear between calls.
    static GRID_SEEN: std::cell::RefCell<Vec<u64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Whether a sequence of `tokens` tokens fits a context budget of `budget` tokens.
pub fn fits_budget(tokens: usize, budget: usize) -> bool {
    tokens <= budget
}

/// Corpus-level view of one token budget.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BudgetSummary {
    pub budget: usize,
    pub meshes: usize,
    pub fitting: usize,
    /// `fitting / meshes` (0 for an empty corpus).
    pub fraction_fitting: f64,
    /// Largest face count among the meshes that fit; `None` when none fits.
    pub max_faces_fitting: Option<usize>,
}

/// Aggregates per-mesh `(tokens, faces)` pairs against `budget` (faces = whatever face count the
/// caller reports, normally N_encoded).
pub fn budget_summary(per_mesh: &[(usize, usize)], budget: usize) -> BudgetSummary {
    let fit: Vec<usize> = per_mesh.iter().filter(|(t, _)| fits_budget(*t, budget)).map(|&(_, f)| f).collect();
    BudgetSummary {
        budget,
        meshes: per_mesh.len(),
        fitting: fit.len(),
        fraction_fitting: if per_mesh.is_empty() { 0.0 } else { fit.len() as f64 / per_mesh.len() as f64 },
        max_faces_fitting: fit.into_iter().max(),
    }
}

/// Locality profile: for each occurrence (sequence order), `p − q` where `p` is its first token
/// and `q` the first token of the nearest earlier occurrence (`q < p`) of any 1-ring neighbour in
/// `enc.mesh`; `None` where no neighbour occurred before.
pub fn locality_profile(enc: &Encoding) -> Vec<Option<u32>> {
    let n = enc.mesh.vertices.len();
    let ring = OneRing::new(&enc.mesh.faces, n);
    let (pos, by_vertex) = positions_by_vertex(&enc.occurrences, n, WindowUnit::Tokens);
    enc.occurrences
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let p = pos[k];
            ring.of(o.vertex)
                .iter()
                .filter_map(|&nb| {
                    let ps = &by_vertex[nb as usize];
                    let i = ps.partition_point(|&q| q < p);
                    (i > 0).then(|| p - ps[i - 1])
                })
                .min()
        })
        .collect()
}

/// Every locality figure of one encoding in one pass (what a corpus run wants): the six
/// local-ratio variants ([`local_ratio_variants`]) and the [`locality_profile`], sharing one
/// 1-ring and one position index. Contract: bit-identical to calling those two functions (same
/// additions in the same order); only faster.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceLocality {
    pub variants: Option<LocalRatioVariants>,
    pub profile: Vec<Option<u32>>,
}

/// See [`SequenceLocality`]; `window` as in [`local_ratio_variants`].
pub fn sequence_locality(enc: &Encoding, window: u32) -> SequenceLocality {
    sequence_locality_with(enc, window, &Ring::of_mesh(&enc.mesh))
}

/// [`sequence_locality`] with the 1-rings of `enc.mesh` already built (`ring` must be
/// [`Ring::of_mesh`]`(&enc.mesh)`), so encodings of one mesh with the same faces, and
/// [`local_ratio_coord_with`], can share them.
pub fn sequence_locality_with(enc: &Encoding, window: u32, ring: &Ring) -> SequenceLocality {
    let occ = &enc.occurrences;
    let n = enc.mesh.vertices.len();
    debug_assert_eq!(ring.offsets.len(), n + 1, "rings of another mesh");
    if starts_increase(occ) {
        return streaming_locality(occ, ring, n, window);
    }
    // Occurrence positions per vertex, CSR: token starts and vertex slots, each ascending.
    let mut offsets = vec![0usize; n + 1];
    for o in occ {
        offsets[o.vertex as usize + 1] += 1;
    }
    for v in 0..n {
        offsets[v + 1] += offsets[v];
    }
    let mut fill = offsets.clone();
    let mut tok_pos = vec![0u32; occ.len()];
    let mut slot_pos = vec![0u32; occ.len()];
    for (k, o) in occ.iter().enumerate() {
        let at = &mut fill[o.vertex as usize];
        tok_pos[*at] = o.start;
        slot_pos[*at] = k as u32;
        *at += 1;
    }
    for v in 0..n {
        // Slots are ascending by construction; token starts are in practice, sort only if not.
        let seg = &mut tok_pos[offsets[v]..offsets[v + 1]];
        if seg.windows(2).any(|w| w[0] > w[1]) {
            seg.sort_unstable();
        }
    }
    let mut found = vec![0u8; ring.list.len()];
    let mut seen_first = vec![false; n];
    let mut seen_any = vec![false; n];
    // [tok_occ, tok_first, vtx_occ, vtx_first] sums and counts
    let mut sum = [0.0f64; 4];
    let mut count = [0usize; 4];
    let mut profile = Vec::with_capacity(occ.len());
    for (k, o) in occ.iter().enumerate() {
        let v = o.vertex;
        let nbrs = ring.of(v);
        let p = o.start;
        let s = k as u32;
        let lo_p = p.saturating_sub(window);
        let lo_s = s.saturating_sub(window);
        let base = ring.offsets[v as usize] as usize;
        let (mut hits_tok, mut hits_vtx) = (0usize, 0usize);
        let mut nearest: Option<u32> = None;
        for (i, &nb) in nbrs.iter().enumerate() {
            let r = offsets[nb as usize]..offsets[nb as usize + 1];
            let ps = &tok_pos[r.clone()];
            let j = ps.partition_point(|&q| q < p);
            if j > 0 {
                let q = ps[j - 1];
                let d = p - q;
                nearest = Some(nearest.map_or(d, |m: u32| m.min(d)));
                if q >= lo_p {
                    hits_tok += 1;
                    found[base + i] |= FOUND_TOK;
                }
            }
            let ss = &slot_pos[r];
            let j = ss.partition_point(|&q| q < s);
            if j > 0 && ss[j - 1] >= lo_s {
                hits_vtx += 1;
                found[base + i] |= FOUND_VTX;
            }
        }
        profile.push(nearest);
        if nbrs.is_empty() {
            continue;
        }
        let deg = nbrs.len() as f64;
        let (st, sv) = (hits_tok as f64 / deg, hits_vtx as f64 / deg);
        sum[0] += st;
        count[0] += 1;
        sum[2] += sv;
        count[2] += 1;
        if !seen_first[v as usize] {
            seen_first[v as usize] = true;
            sum[1] += st;
            count[1] += 1;
            sum[3] += sv;
            count[3] += 1;
        }
        seen_any[v as usize] = true;
    }
    let (uniq_tok, uniq_vtx, uniq_n) = union_sums(&seen_any, &ring, &found);
    finish(sum, count, uniq_tok, uniq_vtx, uniq_n, profile)
}

/// Whether occurrence starts strictly increase (every scheme's case), which lets the fused passes
/// stream: the latest earlier occurrence of a vertex is then simply the last one seen so far.
fn starts_increase(occ: &[Occurrence]) -> bool {
    occ.windows(2).all(|w| w[0].start < w[1].start)
}

/// Bits of the per-ring-entry flags of the union averages: the neighbour was counted at some
/// occurrence, in the token window / in the slot window.
const FOUND_TOK: u8 = 1;
const FOUND_VTX: u8 = 2;

/// "No occurrence yet" in the streaming passes' last-position tables.
const NONE: u32 = u32::MAX;

/// [`sequence_locality`] when occurrence starts strictly increase ([`starts_increase`]): the
/// latest earlier occurrence of a neighbour is the last one seen so far, in tokens and in slots,
/// so no search is needed. Same hits, same additions in the same order.
fn streaming_locality(occ: &[Occurrence], ring: &Ring, n: usize, window: u32) -> SequenceLocality {
    // Last token start and last slot of each vertex side by side: one cache line per lookup.
    let mut last = vec![[NONE; 2]; n];
    let mut found = vec![0u8; ring.list.len()];
    let mut seen_first = vec![false; n];
    let mut sum = [0.0f64; 4];
    let mut count = [0usize; 4];
    let mut profile = Vec::with_capacity(occ.len());
    for (k, o) in occ.iter().enumerate() {
        let v = o.vertex as usize;
        let r = ring.range(o.vertex);
        let p = o.start;
        let s = k as u32;
        let lo_p = p.saturating_sub(window);
        let lo_s = s.saturating_sub(window);
        let (mut hits_tok, mut hits_vtx) = (0usize, 0usize);
        let mut nearest = NONE;
        let deg = r.len();
        for (&nb, flag) in ring.list[r.clone()].iter().zip(&mut found[r]) {
            let [q, qs] = last[nb as usize];
            if q != NONE {
                nearest = nearest.min(p - q);
                // Counted without branches: both window tests are data-dependent coin flips.
                let (t, u) = (q >= lo_p, qs >= lo_s);
                hits_tok += t as usize;
                hits_vtx += u as usize;
                *flag |= t as u8 * FOUND_TOK | u as u8 * FOUND_VTX;
            }
        }
        profile.push((nearest != NONE).then_some(nearest));
        last[v] = [p, s];
        if deg == 0 {
            continue;
        }
        let deg = deg as f64;
        let (st, sv) = (hits_tok as f64 / deg, hits_vtx as f64 / deg);
        sum[0] += st;
        count[0] += 1;
        sum[2] += sv;
        count[2] += 1;
        if !seen_first[v] {
            seen_first[v] = true;
            sum[1] += st;
            count[1] += 1;
            sum[3] += sv;
            count[3] += 1;
        }
    }
    // A vertex took part in the union average when it had an occurrence and neighbours, i.e.
    // exactly when it was counted in the first-occurrence average.
    let (uniq_tok, uniq_vtx, uniq_n) = union_sums(&seen_first, ring, &found);
    finish(sum, count, uniq_tok, uniq_vtx, uniq_n, profile)
}

/// The union averages' parts: over the vertices flagged in `seen`, the sums of the fraction of
/// each one's 1-ring found (the [`FOUND_TOK`] / [`FOUND_VTX`] bits of `found`, indexed like
/// `ring.list`), and how many vertices were summed.
fn union_sums(seen: &[bool], ring: &Ring, found: &[u8]) -> (f64, f64, usize) {
    let (mut uniq_tok, mut uniq_vtx, mut uniq_n) = (0.0f64, 0.0f64, 0usize);
    for (v, &seen) in seen.iter().enumerate() {
        if seen {
            let r = ring.range(v as u32);
            let d = r.len() as f64;
            let f = &found[r];
            uniq_tok += f.iter().filter(|&&b| b & FOUND_TOK != 0).count() as f64 / d;
            uniq_vtx += f.iter().filter(|&&b| b & FOUND_VTX != 0).count() as f64 / d;
            uniq_n += 1;
        }
    }
    (uniq_tok, uniq_vtx, uniq_n)
}

fn finish(sum: [f64; 4], count: [usize; 4], uniq_tok: f64, uniq_vtx: f64, uniq_n: usize, profile: Vec<Option<u32>>) -> SequenceLocality {
    let m = |i: usize| (count[i] > 0).then(|| sum[i] / count[i] as f64);
    let variants = (|| {
        Some(LocalRatioVariants {
            tok_occ: m(0)?,
            tok_first: m(1)?,
            tok_uniq: (uniq_n > 0).then(|| uniq_tok / uniq_n as f64)?,
            vtx_occ: m(2)?,
            vtx_first: m(3)?,
            vtx_uniq: (uniq_n > 0).then(|| uniq_vtx / uniq_n as f64)?,
        })
    })();
    SequenceLocality { variants, profile }
}

/// The 1-rings of the fused passes: [`OneRing`]'s neighbour sets, but each list in the order its
/// members are first met rather than sorted. The passes only count, flag and take minima over a
/// ring, and sum per occurrence (never per neighbour), so the order cannot change a figure, and
/// deduplicating with a mark per vertex skips a sort per vertex (which was a third of the pass).
/// They depend only on the faces and the vertex count, so one build serves every encoding whose
/// mesh has the same faces ([`sequence_locality_with`]).
#[derive(Clone, Debug)]
pub struct Ring {
    offsets: Vec<u32>,
    list: Vec<u32>,
}

impl Ring {
    /// The rings of `m`'s vertices from its faces.
    pub fn of_mesh(m: &mesh::QuantizedMesh) -> Ring {
        Ring::new(&m.faces, m.vertices.len())
    }

    /// Counting sort of the `(corner, other corner)` pairs of `faces` (self-pairs of collapsed
    /// faces dropped), then an in-place duplicate removal per vertex.
    fn new(faces: &[[u32; 3]], n_vertices: usize) -> Ring {
        let mut offsets = vec![0u32; n_vertices + 1];
        for f in faces {
            for i in 0..3 {
                let others = (f[i] != f[(i + 1) % 3]) as u32 + (f[i] != f[(i + 2) % 3]) as u32;
                offsets[f[i] as usize + 1] += others;
            }
        }
        for v in 0..n_vertices {
            offsets[v + 1] += offsets[v];
        }
        let mut fill = offsets.clone();
        let mut list = vec![0u32; offsets[n_vertices] as usize];
        for f in faces {
            for i in 0..3 {
                for j in [(i + 1) % 3, (i + 2) % 3] {
                    if f[i] != f[j] {
                        let at = &mut fill[f[i] as usize];
                        list[*at as usize] = f[j];
                        *at += 1;
                    }
                }
            }
        }
        // Compacting in place: the write position never passes the read position.
        let mut mark = vec![NONE; n_vertices];
        let mut w = 0u32;
        for v in 0..n_vertices {
            let (lo, hi) = (offsets[v], offsets[v + 1]);
            offsets[v] = w;
            for r in lo..hi {
                let x = list[r as usize];
                if mark[x as usize] != v as u32 {
                    mark[x as usize] = v as u32;
                    list[w as usize] = x;
                    w += 1;
                }
            }
        }
        offsets[n_vertices] = w;
        list.truncate(w as usize);
        Ring { offsets, list }
    }

    fn range(&self, v: u32) -> std::ops::Range<usize> {
        self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize
    }

    fn of(&self, v: u32) -> &[u32] {
        &self.list[self.range(v)]
    }

    /// The same rings as [`OneRing`] (each list sorted): for tests.
    #[cfg(test)]
    fn sorted(&self) -> OneRing {
        let n = self.offsets.len() - 1;
        let mut list = Vec::with_capacity(self.list.len());
        for v in 0..n {
            let mut seg = self.of(v as u32).to_vec();
            seg.sort_unstable();
            list.extend(seg);
        }
        OneRing { offsets: self.offsets.iter().map(|&o| o as usize).collect(), list }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh::QuantizedMesh;

    fn enc(occ: &[(u32, u32, u32)], faces: &[[u32; 3]], nv: usize, tokens: usize) -> Encoding {
        Encoding {
            tokens: vec![0; tokens],
            occurrences: occ.iter().map(|&(vertex, start, end)| Occurrence { vertex, start, end }).collect(),
            mesh: QuantizedMesh { levels: 128, vertices: vec![[0, 0, 0]; nv], faces: faces.to_vec() },
        }
    }

    #[test]
    fn ratios() {
        assert_eq!(compression_ratio(9, 1), Some(1.0));
        assert_eq!(compression_ratio(9, 0), None);
        let e = enc(&[], &[[0, 1, 2], [0, 2, 3]], 4, 27);
        let r = compression_ratios(&e, 3).unwrap();
        assert_eq!(r.compression_ratio, 1.5);
        assert_eq!(r.compression_ratio_input, 1.0);
    }

    #[test]
    fn window_bounds_are_half_open() {
        // triangle 0-1-2; occurrences of 0 at 0, 1 at 3, 2 at 103
        let e = enc(&[(0, 0, 3), (1, 3, 6), (2, 103, 106)], &[[0, 1, 2]], 3, 106);
        let o = |unit, averaging| local_ratio(&e, &LocalRatioOptions { window: 100, unit, averaging }).unwrap();
        // vertex 2 at p = 103: window [3, 103) holds 1 (at 3) but not 0 (at 0)
        let tok = (0.0 + 0.5 + 0.5) / 3.0;
        assert!((o(WindowUnit::Tokens, Averaging::PerOccurrence) - tok).abs() < 1e-15);
        // in slots everything is within 100
        let vtx = (0.0 + 0.5 + 1.0) / 3.0;
        assert!((o(WindowUnit::VertexSlots, Averaging::PerOccurrence) - vtx).abs() < 1e-15);
        assert_eq!(locality_profile(&e), vec![None, Some(3), Some(100)]);
    }

    #[test]
    fn averaging_variants_differ_on_revisits() {
        // 0 appears twice: first with no neighbour before it, then after both
        let e = enc(&[(0, 0, 3), (1, 3, 6), (2, 6, 9), (0, 9, 12)], &[[0, 1, 2]], 3, 12);
        let v = local_ratio_variants(&e, 100).unwrap();
        assert!((v.tok_occ - (0.0 + 0.5 + 1.0 + 1.0) / 4.0).abs() < 1e-15);
        assert!((v.tok_first - (0.0 + 0.5 + 1.0) / 3.0).abs() < 1e-15);
        assert!((v.tok_uniq - (1.0 + 0.5 + 1.0) / 3.0).abs() < 1e-15);
    }

    #[test]
    fn budgets() {
        let s = budget_summary(&[(100, 20), (5000, 900), (8000, 1500), (9000, 1200)], 8192);
        assert_eq!((s.fitting, s.max_faces_fitting), (3, Some(1500)));
        assert!((s.fraction_fitting - 0.75).abs() < 1e-15);
        assert_eq!(budget_summary(&[], 10).max_faces_fitting, None);
        assert!(fits_budget(10, 10) && !fits_budget(11, 10));
    }

    #[test]
    fn grid_points_unique_by_bits_equals_sorting() {
        let sorted = |m: &mesh::QuantizedMesh| {
            let mut v = m.vertices.clone();
            v.sort_unstable();
            v.windows(2).all(|w| w[0] != w[1])
        };
        let mut seed = 3u64;
        let mut next = |k: u32| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) as u32 % k
        };
        for (n, span) in [(0usize, 128u32), (1, 128), (50, 128), (50, 4), (3000, 128), (200, 6), (40, 512)] {
            for _ in 0..20 {
                let vertices: Vec<[u32; 3]> = (0..n).map(|_| [next(span), next(span), next(span)]).collect();
                let m = mesh::QuantizedMesh { vertices, faces: vec![], levels: span.max(128) };
                assert_eq!(grid_points_unique(&m), sorted(&m), "{n} points below {span}");
            }
        }
        // corners of the grid, then one repeated (the table is clear again after a repeat)
        let mut m = mesh::QuantizedMesh { vertices: vec![[0, 0, 0], [127, 127, 127], [0, 0, 127], [127, 0, 0]], faces: vec![], levels: 128 };
        assert!(grid_points_unique(&m));
        m.vertices.push([127, 0, 0]);
        assert!(!grid_points_unique(&m));
        m.vertices.pop();
        assert!(grid_points_unique(&m));
    }

    #[test]
    fn fused_locality_equals_the_separate_functions() {
        // fan + strip + isolated face + revisit, tokens with gaps and an out-of-order start
        let faces = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [4, 3, 5], [6, 7, 8], [1, 1, 2]];
        let occ = [(0, 0, 3), (1, 3, 6), (2, 6, 9), (3, 10, 13), (0, 150, 153), (4, 153, 156), (5, 160, 163), (6, 170, 173), (7, 173, 176), (8, 176, 179), (3, 300, 303), (2, 299, 300)];
        let e = enc(&occ, &faces, 10, 310);
        assert_eq!(Ring::new(&faces, 10).sorted(), OneRing::new(&faces, 10));
        for w in [1, 3, 100, 1000] {
            let fused = sequence_locality(&e, w);
            assert_eq!(fused.variants, local_ratio_variants(&e, w), "window {w}");
            assert_eq!(fused.profile, locality_profile(&e));
        }
        let increasing: Vec<(u32, u32, u32)> = occ.iter().copied().filter(|o| o.1 != 299).collect();
        let e2 = enc(&increasing, &faces, 10, 310);
        for w in [1, 3, 100, 1000] {
            let fused = sequence_locality(&e2, w);
            assert_eq!(fused.variants, local_ratio_variants(&e2, w), "streaming, window {w}");
            assert_eq!(fused.profile, locality_profile(&e2));
        }
        let empty = enc(&[], &[], 0, 0);
        assert_eq!(sequence_locality(&empty, 100), SequenceLocality { variants: None, profile: vec![] });
    }

    #[test]
    fn coordinate_reading_streams_to_the_same_figure() {
        // vertices 3 and 9 share 1's grid point, 8 shares 5's; ids 0..10 on a fan, a strip and a revisit
        let faces = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [4, 3, 5], [6, 7, 8], [1, 1, 2], [9, 8, 7]];
        let occ = [(0, 0, 3), (1, 3, 6), (2, 6, 9), (3, 10, 13), (0, 150, 153), (4, 153, 156), (5, 160, 163), (6, 170, 173), (7, 173, 176), (8, 176, 179), (9, 200, 203), (3, 300, 303)];
        let mut e = enc(&occ, &faces, 10, 310);
        for (v, c) in e.mesh.vertices.iter_mut().enumerate() {
            *c = [v as u32, 2, 700];
        }
        e.mesh.vertices[3] = e.mesh.vertices[1];
        e.mesh.vertices[9] = e.mesh.vertices[1];
        e.mesh.vertices[8] = e.mesh.vertices[5];
        let lowest = |v: u32| (0..10).find(|&u| e.mesh.vertices[u as usize] == e.mesh.vertices[v as usize]).unwrap();
        for (wide, w) in [(false, 1), (false, 100), (true, 3), (true, 1000)] {
            let mut e = e.clone();
            if wide {
                e.mesh.vertices[0][2] = 1 << 12; // past the packed sort
            }
            let canon: Vec<Occurrence> = e.occurrences.iter().map(|o| Occurrence { vertex: lowest(o.vertex), ..*o }).collect();
            let want = local_ratio_of(&canon, &e.mesh.faces, 10, &LocalRatioOptions { window: w, ..LocalRatioOptions::default() });
            assert!(want.is_some());
            assert_eq!(local_ratio_coord(&e, w), want, "window {w}");
        }
    }
}
