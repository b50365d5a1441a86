//! Pictures of meshes for reports: flat-shaded views from fixed cameras with mesh defects drawn
//! in distinct colours, rendered on the CPU, deterministic to the pixel, written as PNG.
//!
//! # Choice of rasteriser
//! A small z-buffer triangle rasteriser of our own (`src/raster.rs`, ~250 lines) rather than a crate:
//! * `tiny-skia` (maintained, 2D) would need the painter's algorithm after projection, which is
//!   wrong exactly where we look hardest — self-intersecting faces have no valid back-to-front
//!   order — and its anti-aliased path fills leave seams between adjacent triangles.
//! * `euc` 0.5.3 (3D, z-buffer) pulls in `vek` 0.14 and gives a shader pipeline, but everything
//!   that makes these pictures useful — flat two-sided face lighting, thick depth-tested defect
//!   lines with an x-ray fallback, dots, image-space outlines, captions — would still be ours.
//!
//! Determinism: one thread, faces and edges visited in index order, f32/f64 arithmetic without
//! fused multiply-add (Rust never contracts), ties in the depth test go to the face drawn first.
//! The same input therefore gives the same bytes on every run (and, for a given `png`/`ab_glyph`
//! version, on every x86-64/aarch64 machine). Text is `ab_glyph` with the harness's embedded
//! DejaVuSans; the PNG encoder is the `png` crate.
//!
//! # Conventions
//! * Cameras are fixed and derived from the box of the **referenced** vertices (plus highlighted
//!   ones), normalised (centred, divided by its longest side), so a mesh looks the same whatever
//!   its scale or offset. Each view is then zoomed so that the projected box fills 88 % of it:
//!   zoom differs between views and between meshes of different proportions, never with scale.
//!   Y is up and +Z the front by default (glTF / ShapeNet / Objaverse); [`UpAxis::Z`] for Z-up
//!   data such as the builtin corpus. [`View`] lists the cameras; the default is front ¾, top,
//!   back ¾.
//! * Faces are lit per face (Lambert, light fixed relative to the camera, up-left-front) on
//!   whichever side faces the camera, so inconsistent winding in model outputs does not show as
//!   black faces.
//! * Highlights ([`Highlights`]) are depth-tested: the visible part of a defect is drawn in its
//!   full colour and width, the hidden part as a thin faint "x-ray" line or dot, so a hole behind
//!   the surface still shows where it is without pretending to be in front. Intersecting faces
//!   are filled orange and depth-tested like any face. See [`palette`] for the colours.
//! * A mesh without faces renders as blank views with the note "no faces" (a report still gets a
//!   thumbnail for an empty prediction); invalid input — a non-finite or absurdly large
//!   coordinate, an out-of-range index — is an error, never a panic.

pub mod defects;
pub mod palette;
mod camera;
mod compose;
mod raster;
mod text;

use std::path::Path;

use mesh::Mesh;

pub use crate::camera::{Projection, UpAxis, View};
pub use crate::compose::{render_pair, render_rows, render_views};
pub use crate::defects::{find_defects, find_defects_limited, DefectKinds};

/// Largest accepted absolute coordinate. Far beyond any real model (the observable universe is
/// ~1e27 m), so an input past it is a corrupt file or a decoder bug; well below the point where
/// the box extent or centre could overflow f64.
pub const MAX_ABS_COORDINATE: f64 = 1e30;
/// Accepted range of [`RenderOptions::view_size`] (pixels per square view).
pub const VIEW_SIZE_RANGE: std::ops::RangeInclusive<u32> = 16..=4096;
/// Most views one picture may have.
pub const MAX_VIEWS: usize = 8;

/// Elements of a mesh to draw in highlight colours. Indices refer to the mesh being drawn
/// (vertex indices for edges and vertices, face indices for faces). Order does not matter and
/// duplicates are harmless. [`find_defects`] computes them with the `metrics` definitions.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Highlights {
    /// Edges used by exactly one face (holes, open borders): red, thick.
    pub boundary_edges: Vec<[u32; 2]>,
    /// Edges used by more than two faces: magenta, thick.
    pub non_manifold_edges: Vec<[u32; 2]>,
    /// Pinched (bow-tie) vertices: blue dots.
    pub non_manifold_vertices: Vec<u32>,
    /// Faces in at least one self-intersecting pair: orange fill.
    pub intersecting_faces: Vec<u32>,
}

impl Highlights {
    /// True when nothing is highlighted.
    pub fn is_empty(&self) -> bool {
        self.boundary_edges.is_empty()
            && self.non_manifold_edges.is_empty()
            && self.non_manifold_vertices.is_empty()
            && self.intersecting_faces.is_empty()
    }

    /// One-line count summary for captions, e.g. `"12 boundary edges, 3 intersecting faces"`;
    /// `"no defects highlighted"` when empty. Kinds with zero elements are left out.
    pub fn summary(&self) -> String {
        let parts: Vec<String> = [
            (self.boundary_edges.len(), "boundary edge"),
            (self.non_manifold_edges.len(), "non-manifold edge"),
            (self.non_manifold_vertices.len(), "non-manifold vertex"),
            (self.intersecting_faces.len(), "intersecting face"),
        ]
        .into_iter()
        .filter(|&(n, _)| n > 0)
        .map(|(n, what)| {
            let plural = if n == 1 {
                what.to_string()
            } else if let Some(stem) = what.strip_suffix("vertex") {
                format!("{stem}vertices")
            } else {
                format!("{what}s")
            };
            format!("{n} {plural}")
        })
        .collect();
        if parts.is_empty() {
            "no defects highlighted".into()
        } else {
            parts.join(", ")
        }
    }
}

/// How to draw. `Default` gives three 256-pixel views (front ¾, top, back ¾), orthographic, Y up,
/// with outlines, without wireframe, without view labels.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Width and height of each square view in pixels ([`VIEW_SIZE_RANGE`]).
    pub view_size: u32,
    /// The cameras, left to right (1 to [`MAX_VIEWS`]).
    pub views: Vec<View>,
    pub projection: Projection,
    /// Which world axis is up (default Y).
    pub up: UpAxis,
    /// Darken the silhouette and depth discontinuities (image-space, one pixel wide).
    pub outline: bool,
    /// Draw every edge as a thin dark line (depth-tested). Useful below a few thousand faces.
    pub wireframe: bool,
    /// Write each view's name in its top-left corner.
    pub view_labels: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            view_size: 256,
            views: vec![View::FrontThreeQuarter, View::Top, View::BackThreeQuarter],
            projection: Projection::Orthographic,
            up: UpAxis::Y,
            outline: true,
            wireframe: false,
            view_labels: false,
        }
    }
}

/// Why a picture could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("vertex {vertex} has a non-finite coordinate {position:?}")]
    NonFiniteCoordinate { vertex: usize, position: [f64; 3] },
    #[error("vertex {vertex} has a coordinate beyond ±{MAX_ABS_COORDINATE:e}: {position:?}")]
    CoordinateTooLarge { vertex: usize, position: [f64; 3] },
    #[error("face {face} references vertex {index}, but there are only {vertices} vertices")]
    FaceIndexOutOfRange { face: usize, index: u32, vertices: usize },
    #[error("highlighted {kind} index {index} is out of range (the mesh has {limit})")]
    HighlightOutOfRange { kind: &'static str, index: u32, limit: usize },
    #[error("invalid render options: {0}")]
    InvalidOptions(String),
    #[error("{path}: cannot write PNG: {source}")]
    Io { path: std::path::PathBuf, source: std::io::Error },
}

/// An 8-bit RGB picture, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Image {
    /// A `width × height` picture filled with `color`. Panics if either side is 0 (no PNG can
    /// hold it); every renderer here checks sizes first.
    pub fn new(width: u32, height: u32, color: [u8; 3]) -> Image {
        assert!(width > 0 && height > 0, "image sides must be positive");
        let rgb = color.repeat(width as usize * height as usize);
        Image { width, height, rgb }
    }
    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The pixels, 3 bytes each, row-major from the top-left.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }
    /// The colour at `(x, y)`. Panics when outside the picture.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(x < self.width && y < self.height, "pixel ({x}, {y}) outside {}×{}", self.width, self.height);
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
    pub(crate) fn set(&mut self, x: u32, y: u32, c: [u8; 3]) {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        self.rgb[i..i + 3].copy_from_slice(&c);
    }
    /// Blends `c` over the pixel with weight `alpha` in `[0, 1]`; out-of-range coordinates are ignored.
    pub(crate) fn blend(&mut self, x: i64, y: i64, c: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 || alpha <= 0.0 {
            return;
        }
        let a = alpha.min(1.0);
        let old = self.pixel(x as u32, y as u32);
        let mix = |o: u8, n: u8| (o as f32 + (n as f32 - o as f32) * a + 0.5) as u8;
        self.set(x as u32, y as u32, [mix(old[0], c[0]), mix(old[1], c[1]), mix(old[2], c[2])]);
    }
    /// Copies `src` with its top-left corner at `(x0, y0)`, clipped to this picture.
    pub(crate) fn blit(&mut self, src: &Image, x0: u32, y0: u32) {
        for y in 0..src.height.min(self.height.saturating_sub(y0)) {
            let w = src.width.min(self.width.saturating_sub(x0)) as usize * 3;
            let s = y as usize * src.width as usize * 3;
            let d = ((y0 + y) as usize * self.width as usize + x0 as usize) * 3;
            self.rgb[d..d + w].copy_from_slice(&src.rgb[s..s + w]);
        }
    }
    /// The picture as PNG bytes (8-bit RGB, default compression). Same picture → same bytes.
    pub fn to_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            // Writing a well-sized RGB buffer into a Vec cannot fail: the sides are positive
            // (checked in `new`) and the buffer length is width·height·3 by construction.
            let mut w = enc.write_header().expect("PNG header into a Vec");
            w.write_image_data(&self.rgb).expect("PNG data into a Vec");
        }
        out
    }
    /// Writes [`Image::to_png`] to `path` (created or truncated).
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<(), RenderError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_png()).map_err(|source| RenderError::Io { path: path.to_path_buf(), source })
    }
}

/// One row of a comparison picture: a mesh, its highlights and a caption drawn above its views.
#[derive(Clone, Copy, Debug)]
pub struct Panel<'a> {
    pub mesh: &'a Mesh,
    pub highlights: &'a Highlights,
    pub caption: &'a str,
}

/// Height in pixels of the caption strip [`render_rows`] puts above each row.
pub fn caption_height(view_size: u32) -> u32 {
    (view_size / 14).clamp(14, 40)
}

