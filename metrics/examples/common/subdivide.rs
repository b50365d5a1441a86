//! Midpoint subdivision as `bench eval` makes its large meshes (each triangle into four, shared
//! edge midpoints).

pub fn subdivide(m: &mesh::Mesh) -> mesh::Mesh {
    let mut positions = m.positions.clone();
    let mut mid = std::collections::HashMap::new();
    let mut faces = Vec::with_capacity(m.faces.len() * 4);
    for &[a, b, c] in &m.faces {
        let mut midpoint = |x: u32, y: u32| -> u32 {
            *mid.entry((x.min(y), x.max(y))).or_insert_with(|| {
                let (p, q): ([f64; 3], [f64; 3]) = (positions[x as usize], positions[y as usize]);
                positions.push([0, 1, 2].map(|k| 0.5 * (p[k] + q[k])));
                (positions.len() - 1) as u32
            })
        };
        let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
        faces.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    mesh::Mesh::new(positions, faces)
}
