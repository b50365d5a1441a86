//! `meshbench render`: a PNG of one mesh (optionally under its ground truth) with defects
//! highlighted. The drawing and the defect lists live in the `render` crate.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{anyhow, Context};
use mesh::{Geometry, Mesh};
use render::{find_defects_limited, render_pair, render_rows, Highlights, Panel, Projection, RenderOptions, UpAxis};

use crate::cli::RenderArgs;

/// Loads a mesh file, or `builtin:NAME` from the builtin corpus. A point-only file gives a mesh
/// without faces (drawn as blank views with a note).
fn load(spec: &Path) -> anyhow::Result<(String, Mesh)> {
    let text = spec.to_string_lossy();
    if let Some(name) = text.strip_prefix("builtin:") {
        let b = mesh::builtin::corpus()
            .into_iter()
            .find(|b| b.name == name)
            .ok_or_else(|| anyhow!("no builtin mesh named {name:?} (see `meshbench corpus builtin`)"))?;
        return Ok((text.into_owned(), b.mesh));
    }
    let loaded = mesh::io::load(spec)?;
    let name = spec.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| text.into_owned());
    let mesh = match loaded.geometry {
        Geometry::Mesh(m) => m,
        Geometry::Points(p) => Mesh::new(p.points, Vec::new()),
    };
    Ok((name, mesh))
}

fn caption(name: &str, mesh: &Mesh, h: &Highlights, highlighting: bool) -> String {
    let mut c = format!("{name}: {} faces", mesh.faces.len());
    if highlighting {
        c.push_str("; ");
        c.push_str(&h.summary());
    }
    c
}

pub fn render(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    let opts = RenderOptions {
        view_size: args.size,
        views: args.views.clone(),
        projection: if args.perspective { Projection::Perspective { camera_distance: 3.0 } } else { Projection::Orthographic },
        up: if args.up == "z" { UpAxis::Z } else { UpAxis::Y },
        outline: true,
        wireframe: args.wireframe,
        view_labels: args.view_labels,
    };
    let highlighting = args.highlight != render::DefectKinds::NONE;
    let (name, mesh) = load(&args.mesh)?;
    let (h, exceeded) = find_defects_limited(&mesh, args.highlight, args.si_mode, args.max_pairs).with_context(|| format!("{name}"))?;
    if exceeded {
        eprintln!("{name}: self-intersection budget exceeded (--max-pairs {}); highlighting the faces found so far", args.max_pairs);
    }
    let pred_caption = caption(&name, &mesh, &h, highlighting);
    let image = match &args.gt {
        None => render_rows(&[Panel { mesh: &mesh, highlights: &h, caption: &pred_caption }], &opts),
        Some(gt_path) => {
            let (gt_name, gt) = load(gt_path)?;
            let (hg, gt_exceeded) = find_defects_limited(&gt, args.highlight, args.si_mode, args.max_pairs).with_context(|| format!("{gt_name}"))?;
            if gt_exceeded {
                eprintln!("{gt_name}: self-intersection budget exceeded (--max-pairs {}); highlighting the faces found so far", args.max_pairs);
            }
            let gt_caption = format!("ground truth {}", caption(&gt_name, &gt, &hg, highlighting));
            render_pair(
                Panel { mesh: &gt, highlights: &hg, caption: &gt_caption },
                Panel { mesh: &mesh, highlights: &h, caption: &pred_caption },
                &opts,
            )
        }
    }
    .with_context(|| format!("{name}"))?;
    image.save_png(&args.out)?;
    println!("wrote {} ({}×{}): {}", args.out.display(), image.width(), image.height(), pred_caption);
    Ok(ExitCode::from(crate::exit::EXIT_OK))
}
