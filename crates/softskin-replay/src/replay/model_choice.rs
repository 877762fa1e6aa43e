//! The model a replay uses: `--model`, else the log's `model.toml`
//! attachment; and whether a given model describes the log's skin.

use crate::error::ReplayError;
use crate::schema::ATTACHMENT_MODEL;
use softskin_model::ModelFile;

/// The model to replay with: from `--model`, or the log's attachment.
pub(super) fn model_from_options(name: &str) -> Result<ModelFile, ReplayError> {
    softskin_model::load(name).map_err(|error| ReplayError::Model {
        source_name: format!("--model {name}"),
        error,
    })
}

/// How two models' skins differ in layout (number of paths, or where a path
/// runs: its azimuth at the base and the top), `None` when they agree. A
/// calibrated model of the same skin agrees; a twisting skin's model for a
/// parallel skin's log does not.
pub(super) fn layout_mismatch(given: &ModelFile, log: &ModelFile) -> Option<String> {
    let (Ok(a), Ok(b)) = (given.to_segment(), log.to_segment()) else {
        return None;
    };
    if a.n_paths() != b.n_paths() {
        return Some(format!("{} paths, the log's {}", a.n_paths(), b.n_paths()));
    }
    let (la, lb) = (a.body().length, b.body().length);
    for (k, (pa, pb)) in a.paths().zip(b.paths()).enumerate() {
        let ends_a = [pa.azimuth(0.0), pa.azimuth(la)];
        let ends_b = [pb.azimuth(0.0), pb.azimuth(lb)];
        if ends_a
            .iter()
            .zip(ends_b.iter())
            .any(|(x, y)| (x - y).abs() > 1e-3)
        {
            return Some(format!(
                "path {} runs from {:.1} to {:.1} deg, the log's from {:.1} to {:.1} deg",
                k + 1,
                ends_a[0].to_degrees(),
                ends_a[1].to_degrees(),
                ends_b[0].to_degrees(),
                ends_b[1].to_degrees()
            ));
        }
    }
    None
}

pub(super) fn model_from_bytes(bytes: &[u8]) -> Result<ModelFile, ReplayError> {
    let text = String::from_utf8_lossy(bytes);
    ModelFile::from_toml_str(&text).map_err(|error| ReplayError::Model {
        source_name: format!("attachment {ATTACHMENT_MODEL}"),
        error,
    })
}
