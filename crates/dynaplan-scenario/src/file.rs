//! Problem-set files: a versioned header, then one checksummed record per problem.
//!
//! Layout (all integers little-endian):
//!
//! ```text
//! magic    "DYNAPLAN-PROBLEMS\n"            18 bytes
//! version  u32                              FORMAT_VERSION
//! header   u32 length, u32 CRC-32, JSON     SetHeader
//! records  u32 length, u32 CRC-32, JSON     ProblemSpec, repeated to the end of the file
//! ```
//!
//! Records are appended one at a time and flushed, so an interrupted generation leaves every
//! finished problem readable; a record cut off at the end of the file is reported (and dropped
//! when the set is resumed), a record whose checksum fails is an error.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{ProblemSetError, Result};
use crate::generate::GeneratorConfig;
use crate::problem_spec::ProblemSpec;

/// The bytes every problem-set file starts with.
pub const MAGIC: &[u8; 18] = b"DYNAPLAN-PROBLEMS\n";
/// The format version this build writes (it reads this one and versions 1 and 2).
///
/// Versions 2 and 3 changed no byte of the layout, only defaults: a world whose record does not
/// say `time_model` is in the continuous model (the library's default) from version 2 on, and in
/// the discrete one in version 1, whose files were all drawn in it; a record that does not say
/// `goal_test` holds the goal until rest from version 3 on, and tests the arrival only (the
/// paper's test, under which they were all drawn) in versions 1 and 2.
pub const FORMAT_VERSION: u32 = 3;

/// The oldest format version this build reads.
pub const OLDEST_READABLE_VERSION: u32 = 1;
/// Largest record accepted (guards against reading garbage lengths).
const MAX_RECORD: u32 = 1 << 30;

/// What a problem set is: how its problems were made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetHeader {
    /// Environment name (or a label for imported problems).
    pub env: String,
    /// Seed of the set (problem `i` has seed `problem_seed(set_seed, i)`), if generated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub set_seed: Option<u64>,
    /// Whether only problems Dijkstra-H fails (and SIPP solves) were kept.
    #[serde(default)]
    pub hard: bool,
    /// Generator settings, if generated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<GeneratorConfig>,
    /// The environment preset the problems were drawn from (paths portable), if generated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<crate::EnvPreset>,
    /// Program and version that wrote the file.
    pub created_by: String,
    /// Which slice of a larger set this file holds (`dynaplan generate --shard`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<crate::shard::Shard>,
}

/// A problem set read from a file.
#[derive(Debug, Clone)]
pub struct ProblemSet {
    /// The header.
    pub header: SetHeader,
    /// The problems, in file order.
    pub problems: Vec<ProblemSpec>,
    /// Bytes of a record cut off at the end of the file (0 when the file is whole).
    pub truncated_bytes: u64,
    /// Byte offset just past the last whole record.
    pub valid_len: u64,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ProblemSetError + '_ {
    move |source| ProblemSetError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn format(path: &Path, message: impl Into<String>) -> ProblemSetError {
    ProblemSetError::Format {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// A frame's body, its stored checksum, and the offset just past it.
type Frame<'a> = (&'a [u8], u32, usize);

/// Reads one `length, crc, bytes` frame; `Ok(None)` at a clean end, `Err(n)` for a frame cut
/// off after `n` bytes.
fn read_frame(bytes: &[u8], at: usize) -> std::result::Result<Option<Frame<'_>>, usize> {
    let rest = &bytes[at..];
    if rest.is_empty() {
        return Ok(None);
    }
    if rest.len() < 8 {
        return Err(rest.len());
    }
    let len = u32::from_le_bytes(rest[0..4].try_into().expect("4 bytes"));
    let crc = u32::from_le_bytes(rest[4..8].try_into().expect("4 bytes"));
    let end = 8usize.saturating_add(len as usize);
    if len > MAX_RECORD || rest.len() < end {
        return Err(rest.len());
    }
    Ok(Some((&rest[8..end], crc, at + end)))
}

/// Whether a whole, checksummed record starts somewhere in `bytes[from..]` (at a byte where a
/// frame's JSON body would open with `{`): what tells a damaged length field, which hides the
/// records after it, from a file cut inside its last record.
fn whole_record_after(bytes: &[u8], from: usize) -> bool {
    (from..bytes.len().saturating_sub(8)).any(|at| {
        bytes.get(at + 8) == Some(&b'{')
            && matches!(read_frame(bytes, at), Ok(Some((body, crc, _))) if crc32fast::hash(body) == crc)
    })
}

impl ProblemSet {
    /// Reads a problem-set file. A file cut off inside a record is an error
    /// ([`ProblemSetError::Truncated`], saying how many problems precede the cut); read it with
    /// [`ProblemSet::read_readable`] to use those.
    pub fn read(path: &Path) -> Result<ProblemSet> {
        let set = ProblemSet::read_readable(path)?;
        if set.truncated_bytes > 0 {
            return Err(ProblemSetError::Truncated {
                path: path.to_path_buf(),
                readable: set.problems.len(),
                offset: set.valid_len,
                cut_bytes: set.truncated_bytes,
            });
        }
        Ok(set)
    }

    /// Reads a problem-set file, accepting one cut off inside its last record (as an interrupted
    /// `dynaplan generate` leaves it): the whole records before the cut, and the cut's size in
    /// [`ProblemSet::truncated_bytes`]. A damaged record is an error all the same, including a
    /// damaged length field that would make the rest of the file look cut off.
    pub fn read_readable(path: &Path) -> Result<ProblemSet> {
        // the magic bytes first: a file that is not a set (`/dev/zero`, say) is not read whole
        let mut file = File::open(path).map_err(io(path))?;
        let mut bytes = Vec::new();
        (&mut file)
            .take(MAGIC.len() as u64 + 4)
            .read_to_end(&mut bytes)
            .map_err(io(path))?;
        if bytes.len() == MAGIC.len() + 4 && &bytes[..MAGIC.len()] == MAGIC {
            file.read_to_end(&mut bytes).map_err(io(path))?;
        }
        if bytes.len() < MAGIC.len() + 4 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(format(
                path,
                "not a dynaplan problem-set file (bad magic bytes)",
            ));
        }
        let version = u32::from_le_bytes(
            bytes[MAGIC.len()..MAGIC.len() + 4]
                .try_into()
                .expect("4 bytes"),
        );
        if !(OLDEST_READABLE_VERSION..=FORMAT_VERSION).contains(&version) {
            return Err(ProblemSetError::Version {
                path: path.to_path_buf(),
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        let at = MAGIC.len() + 4;
        let (body, crc, mut at) = match read_frame(&bytes, at) {
            Ok(Some(f)) => f,
            _ => return Err(format(path, "the header is cut off")),
        };
        if crc32fast::hash(body) != crc {
            return Err(format(path, "the header's checksum does not match"));
        }
        let header: SetHeader =
            serde_json::from_slice(body).map_err(|e| format(path, format!("header: {e}")))?;
        let mut problems = Vec::new();
        let mut truncated_bytes = 0;
        loop {
            match read_frame(&bytes, at) {
                Ok(None) => break,
                Err(n) => {
                    // the rest whole under the stored checksum: the last record, its length damaged
                    let rest = &bytes[at..];
                    let whole_rest = rest.len() > 8
                        && crc32fast::hash(&rest[8..])
                            == u32::from_le_bytes(rest[4..8].try_into().expect("4 bytes"));
                    if whole_rest || whole_record_after(&bytes, at + 1) {
                        return Err(ProblemSetError::Corrupt {
                            path: path.to_path_buf(),
                            index: problems.len(),
                            offset: at as u64,
                            message: "its length field runs past the end of the file, yet whole \
                                      records follow it: the length is damaged"
                                .into(),
                        });
                    }
                    truncated_bytes = n as u64;
                    break;
                }
                Ok(Some((body, crc, next))) => {
                    let corrupt = |message: String| ProblemSetError::Corrupt {
                        path: path.to_path_buf(),
                        index: problems.len(),
                        offset: at as u64,
                        message,
                    };
                    if crc32fast::hash(body) != crc {
                        return Err(corrupt("checksum does not match".into()));
                    }
                    let spec = if version < FORMAT_VERSION {
                        legacy_spec(body, version)
                    } else {
                        serde_json::from_slice(body)
                    }
                    .map_err(|e| corrupt(e.to_string()))?;
                    problems.push(spec);
                    at = next;
                }
            }
        }
        Ok(ProblemSet {
            header,
            problems,
            truncated_bytes,
            valid_len: at as u64,
        })
    }

    /// Problem `index`, or an error naming the set's size.
    pub fn get(&self, index: usize) -> Result<&ProblemSpec> {
        self.problems.get(index).ok_or(ProblemSetError::Index {
            index,
            len: self.problems.len(),
        })
    }

    /// Number of problems.
    pub fn len(&self) -> usize {
        self.problems.len()
    }

    /// Whether the set holds no problem.
    pub fn is_empty(&self) -> bool {
        self.problems.is_empty()
    }
}

/// Appends problems to a problem-set file, one flushed record at a time.
#[derive(Debug)]
pub struct ProblemSetWriter {
    path: PathBuf,
    out: BufWriter<File>,
    written: usize,
}

/// A record of an older version: its goal tested at the arrival only, and (version 1) its world
/// in the discrete time model, unless it says otherwise.
fn legacy_spec(body: &[u8], version: u32) -> serde_json::Result<ProblemSpec> {
    let mut value: serde_json::Value = serde_json::from_slice(body)?;
    if version == 1
        && let Some(world) = value.get_mut("world").and_then(|w| w.as_object_mut())
    {
        world
            .entry("time_model")
            .or_insert_with(|| serde_json::Value::from("discrete"));
    }
    if let Some(record) = value.as_object_mut() {
        record
            .entry("goal_test")
            .or_insert_with(|| serde_json::Value::from("arrival"));
    }
    serde_json::from_value(value)
}

fn frame(body: &[u8]) -> Vec<u8> {
    let mut v = Vec::with_capacity(body.len() + 8);
    v.extend_from_slice(&(body.len() as u32).to_le_bytes());
    v.extend_from_slice(&crc32fast::hash(body).to_le_bytes());
    v.extend_from_slice(body);
    v
}

impl ProblemSetWriter {
    /// Creates (or replaces) `path` with `header` and no problem.
    pub fn create(path: &Path, header: &SetHeader) -> Result<ProblemSetWriter> {
        let mut out = BufWriter::new(File::create(path).map_err(io(path))?);
        let body = serde_json::to_vec(header).map_err(|e| format(path, e.to_string()))?;
        out.write_all(MAGIC)
            .and_then(|_| out.write_all(&FORMAT_VERSION.to_le_bytes()))
            .and_then(|_| out.write_all(&frame(&body)))
            .and_then(|_| out.flush())
            .map_err(io(path))?;
        Ok(ProblemSetWriter {
            path: path.to_path_buf(),
            out,
            written: 0,
        })
    }

    /// Opens an existing set to append to, dropping a record cut off at its end. Returns the
    /// writer and the set as read.
    pub fn resume(path: &Path) -> Result<(ProblemSetWriter, ProblemSet)> {
        let set = ProblemSet::read_readable(path)?;
        let mut f = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io(path))?;
        f.set_len(set.valid_len).map_err(io(path))?;
        f.seek(SeekFrom::End(0)).map_err(io(path))?;
        Ok((
            ProblemSetWriter {
                path: path.to_path_buf(),
                out: BufWriter::new(f),
                written: set.problems.len(),
            },
            set,
        ))
    }

    /// Appends one problem and flushes it to the file.
    pub fn write(&mut self, spec: &ProblemSpec) -> Result<()> {
        let body = serde_json::to_vec(spec).map_err(|e| format(&self.path, e.to_string()))?;
        self.out
            .write_all(&frame(&body))
            .and_then(|_| self.out.flush())
            .map_err(io(&self.path))?;
        self.written += 1;
        Ok(())
    }

    /// Problems in the file so far.
    pub fn len(&self) -> usize {
        self.written
    }

    /// Whether the file holds no problem yet.
    pub fn is_empty(&self) -> bool {
        self.written == 0
    }
}
