//! Published figures Table 1 is printed beside. These are quotations, not measurements: the paper's
//! Table 1 and ablation text (`../shared/reference/paper-tables.md`, from `nautilus-paper.tex`), and
//! the original authors' code run unchanged on the shared 1,500-mesh CC0 corpus
//! (`../shared/reference/tokenizers.md` §5.1b, `tokenizers-2.md` results table), and the claimed
//! figures of the schemes published after Nautilus.

/// The paper's figures for one of our tokenizers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperFigures {
    pub compression_ratio: Option<f64>,
    pub local_ratio: Option<f64>,
}

/// Table 1 (AMT, EdgeRunner, Nautilus = Algorithm 1, continuous traversal) and Sec. 4.4's
/// ablation compression ratios (Comp. only 0.549, Rep. only 0.484). Dataset: the authors' 311K
/// curated Objaverse meshes, not any corpus we can run.
pub fn paper(tokenizer: &str) -> Option<PaperFigures> {
    let (c, l) = match tokenizer {
        "amt" => (Some(0.462), Some(0.378)),
        "edgerunner" => (Some(0.474), Some(0.461)),
        "nautilus" => (Some(0.275), Some(0.554)),
        "nautilus-comp-only" => (Some(0.549), None),
        "nautilus-rep-only" => (Some(0.484), None),
        _ => return None,
    };
    Some(PaperFigures { compression_ratio: c, local_ratio: l })
}

/// The original code's figures on the shared corpus (reference protocol).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OriginalCodeFigures {
    /// The golden pipeline it comes from.
    pub pipeline: &'static str,
    pub compression_ratio: f64,
    pub compression_ratio_input: f64,
    /// `tok_occ` of the original code's output (not measured for the schemes of tokenizers-2.md).
    pub local_ratio: Option<f64>,
    /// Median time per mesh of the original code (Python unless noted), ms.
    pub median_ms_per_mesh: Option<f64>,
    /// Mean time per mesh of the original code, ms, where measured.
    pub mean_ms_per_mesh: Option<f64>,
    /// Meshes the original code refuses (tokenizers-2.md), where it refuses any.
    pub rejected: Option<usize>,
}

/// tokenizers.md §5.1b and tokenizers-2.md (results table: mean ratio with N = faces tokenized
/// and with N = input faces, median / mean ms per mesh, rejections), keyed by our tokenizer name.
pub fn original_code_shared_corpus(tokenizer: &str) -> Option<OriginalCodeFigures> {
    let f = |pipeline, c, ci, l, ms| {
        Some(OriginalCodeFigures {
            pipeline,
            compression_ratio: c,
            compression_ratio_input: ci,
            local_ratio: Some(l),
            median_ms_per_mesh: ms,
            mean_ms_per_mesh: None,
            rejected: None,
        })
    };
    let g = |pipeline, c, ci, median, mean, rejected| {
        Some(OriginalCodeFigures {
            pipeline,
            compression_ratio: c,
            compression_ratio_input: ci,
            local_ratio: None,
            median_ms_per_mesh: Some(median),
            mean_ms_per_mesh: Some(mean),
            rejected,
        })
    };
    match tokenizer {
        "nautilus-release" => f("nautilus (release, Python)", 0.290, 0.272, 0.586, Some(50.0)),
        "nautilus" => f("nautilus_v1_continuous (Python)", 0.299, 0.281, 0.608, None),
        "amt" => f("amt (Python)", 0.506, 0.462, 0.506, Some(36.0)),
        "edgerunner" => f("edgerunner (C++)", 0.489, 0.489, 0.565, Some(1.8)),
        "bpt" => f("bpt (Python)", 0.268, 0.252, 0.624, Some(53.0)),
        "deepmesh" => g("deepmesh (Python, 9-bit preprocessing)", 0.3880, 0.3864, 141.0, 636.0, None),
        "silksong" => g("silksong (Python)", 0.2628, 0.2398, 321.0, 863.0, Some(75)),
        "treemeshgpt" => g("treemeshgpt (Python, 7 bit)", 0.2270, 0.2205, 22.0, 43.0, Some(822)),
        "meshxl" => g("meshxl (Python)", 1.0, 1.0, 16.0, 38.0, None),
        _ => None,
    }
}

/// What the authors of a scheme published after Nautilus claim for its compression ratio
/// (tokenizers-2.md §1.5, §2.6, §3.3, §4), measured on their own (denser) training data.
pub fn claimed_compression(tokenizer: &str) -> Option<(f64, &'static str)> {
    Some(match tokenizer {
        "deepmesh" => (0.28, "\"72 % compression rate\" (third-party summaries of the paper)"),
        "silksong" => (0.22, "\"approximately 22 %\" (project page)"),
        "treemeshgpt" => (0.22, "\"22 % compression rate compared to naive tokenization\" (README, paper)"),
        "meshxl" => (1.0, "naive 9 tokens per face, by construction"),
        _ => return None,
    })
}

/// EdgeRunner's local ratio on the shared corpus read two ways (issue 12): the original-code
/// figure identifies vertices by quantised coordinates, meshbench's id reading of the same
/// sequences gives the second.
pub const EDGERUNNER_LOCAL_COORD_VS_ID: (f64, f64) = (0.5646, 0.5687);

/// Whole-corpus wall time of the original code on the shared corpus (§5.1b), for the bench.
pub const ORIGINAL_CODE_CORPUS_SECONDS: &str = "~400 s per Python pipeline (Nautilus, AMT, BPT), ~6 s for EdgeRunner (C++)";

/// Number of meshes of the shared corpus the §5.1b figures are over.
pub const SHARED_CORPUS_MESHES: usize = 1500;
