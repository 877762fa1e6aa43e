//! The model a replay uses: `--model`, else the log's `model.toml`
//! attachment; and whether a given model describes the log's skin.

use crate::error::ReplayError;
use crate::schema::ATTACHMENT_MODEL;
use softskin_model::{ChainFile, ChainModel, ModelFile};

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

/// The chain to replay with, and where it came from: `--model` when it
/// names a chain, else the log's attachment when it is a chain file;
/// `None` for a segment's model.
/// The log's `model.toml` attachment read from the stream, for a log
/// without a summary section: up to the first sensor sample (the input
/// stage takes a later one as a segment's, as it always has).
pub(super) fn streamed_attachment(input: &std::path::Path) -> Option<Vec<u8>> {
    use crate::reader::{Event, LogReader};
    let file = std::fs::File::open(input).ok()?;
    let mut reader = LogReader::new(std::io::BufReader::new(file));
    while let Some(Ok(event)) = reader.next() {
        match event {
            Event::Attachment { name, data, .. } if name == ATTACHMENT_MODEL => return Some(data),
            Event::Message(m) if m.channel.topic == crate::schema::TOPIC_SENSORS => return None,
            _ => {}
        }
    }
    None
}

pub(super) fn chain_of(
    given: Option<&str>,
    attached: Option<&[u8]>,
) -> Result<Option<(ChainModel, String)>, ReplayError> {
    match (given, attached) {
        (Some(name), _) if softskin_model::names_a_chain(name) => {
            let c = softskin_model::load_chain(name).map_err(|error| ReplayError::Model {
                source_name: format!("--model {name}"),
                error,
            })?;
            Ok(Some((c, format!("--model {name}"))))
        }
        (None, Some(bytes)) => {
            let text = String::from_utf8_lossy(bytes);
            if !softskin_model::is_chain_text(&text) {
                return Ok(None);
            }
            let c = ChainFile::from_toml_str(&text).map_err(|error| ReplayError::Model {
                source_name: format!("attachment {ATTACHMENT_MODEL}"),
                error,
            })?;
            Ok(Some((c, format!("log attachment {ATTACHMENT_MODEL}"))))
        }
        _ => Ok(None),
    }
}

pub(super) fn model_from_bytes(bytes: &[u8]) -> Result<ModelFile, ReplayError> {
    let text = String::from_utf8_lossy(bytes);
    if softskin_model::is_chain_text(&text) {
        // (a chain's log is found before: [`chain_of`])
        return Err(ReplayError::Model {
            source_name: format!("attachment {ATTACHMENT_MODEL}"),
            error: softskin_model::ModelError::invalid(
                "segments",
                "a chain file where a segment's model was expected",
            ),
        });
    }
    ModelFile::from_toml_str(&text).map_err(|error| ReplayError::Model {
        source_name: format!("attachment {ATTACHMENT_MODEL}"),
        error,
    })
}
