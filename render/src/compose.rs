//! Composing images: a mesh's views side by side, ground truth beside prediction, captioned rows;
//! the options and the mesh are checked before anything is drawn.

use mesh::Mesh;
use crate::*;

/// Draws `mesh` from each camera of `opts.views`, side by side, left to right, in one picture of
/// `views.len() · view_size × view_size` pixels, with `highlights` on top (see the crate docs).
///
/// Errors: a non-finite coordinate or one beyond [`MAX_ABS_COORDINATE`] on any vertex
/// (referenced or not), a face or highlight index out of range, options out of range. A mesh
/// without faces is not an error: its views are blank with the note "no faces".
pub fn render_views(mesh: &Mesh, highlights: &Highlights, opts: &RenderOptions) -> Result<Image, RenderError> {
    check_options(opts)?;
    check_mesh(mesh, highlights)?;
    let n = opts.views.len() as u32;
    let mut image = Image::new(n * opts.view_size, opts.view_size, palette::BACKGROUND);
    let prepared = (!mesh.faces.is_empty()).then(|| raster::Prepared::new(mesh, highlights));
    for (i, &view) in opts.views.iter().enumerate() {
        let tile = raster::draw_view(mesh, highlights, prepared.as_ref(), view, opts);
        image.blit(&tile, i as u32 * opts.view_size, 0);
    }
    Ok(image)
}

/// Ground truth above prediction, each row captioned and drawn as [`render_views`] draws it (each
/// mesh framed on its own box), same cameras per column. Errors as [`render_views`].
pub fn render_pair(gt: Panel<'_>, pred: Panel<'_>, opts: &RenderOptions) -> Result<Image, RenderError> {
    render_rows(&[gt, pred], opts)
}

/// Any number of captioned rows stacked top to bottom (see [`render_pair`]). At least one row.
/// Each row is a caption strip of [`caption_height`] pixels over the row's views.
pub fn render_rows(rows: &[Panel<'_>], opts: &RenderOptions) -> Result<Image, RenderError> {
    check_options(opts)?;
    if rows.is_empty() {
        return Err(RenderError::InvalidOptions("no rows to draw".into()));
    }
    let strip = caption_height(opts.view_size);
    let width = opts.views.len() as u32 * opts.view_size;
    let row_h = strip + opts.view_size;
    let mut image = Image::new(width, row_h * rows.len() as u32, palette::BACKGROUND);
    for (r, panel) in rows.iter().enumerate() {
        let views = render_views(panel.mesh, panel.highlights, opts)?;
        let y0 = r as u32 * row_h;
        let mut caption = Image::new(width, strip, palette::CAPTION_BACKGROUND);
        let px = strip as f32 * 0.72;
        text::draw(&mut caption, panel.caption, 4.0, (strip as f32 - px) / 2.0, px, palette::TEXT);
        image.blit(&caption, 0, y0);
        image.blit(&views, 0, y0 + strip);
    }
    Ok(image)
}

fn check_options(opts: &RenderOptions) -> Result<(), RenderError> {
    if !VIEW_SIZE_RANGE.contains(&opts.view_size) {
        return Err(RenderError::InvalidOptions(format!(
            "view size {} outside {}..={}",
            opts.view_size,
            VIEW_SIZE_RANGE.start(),
            VIEW_SIZE_RANGE.end()
        )));
    }
    if opts.views.is_empty() || opts.views.len() > MAX_VIEWS {
        return Err(RenderError::InvalidOptions(format!("{} views (expected 1 to {MAX_VIEWS})", opts.views.len())));
    }
    if let Projection::Perspective { camera_distance } = opts.projection {
        if !(camera_distance.is_finite() && camera_distance >= camera::MIN_CAMERA_DISTANCE) {
            return Err(RenderError::InvalidOptions(format!(
                "camera distance {camera_distance} (expected finite and ≥ {})",
                camera::MIN_CAMERA_DISTANCE
            )));
        }
    }
    Ok(())
}

pub(crate) fn check_mesh(mesh: &Mesh, h: &Highlights) -> Result<(), RenderError> {
    for (vertex, p) in mesh.positions.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(RenderError::NonFiniteCoordinate { vertex, position: *p });
        }
        if p.iter().any(|c| c.abs() > MAX_ABS_COORDINATE) {
            return Err(RenderError::CoordinateTooLarge { vertex, position: *p });
        }
    }
    let nv = mesh.positions.len();
    for (face, f) in mesh.faces.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&i| i as usize >= nv) {
            return Err(RenderError::FaceIndexOutOfRange { face, index, vertices: nv });
        }
    }
    let check = |kind: &'static str, index: u32, limit: usize| {
        if (index as usize) < limit {
            Ok(())
        } else {
            Err(RenderError::HighlightOutOfRange { kind, index, limit })
        }
    };
    for e in h.boundary_edges.iter().chain(&h.non_manifold_edges) {
        for &v in e {
            check("edge vertex", v, nv)?;
        }
    }
    for &v in &h.non_manifold_vertices {
        check("vertex", v, nv)?;
    }
    for &f in &h.intersecting_faces {
        check("face", f, mesh.faces.len())?;
    }
    Ok(())
}
