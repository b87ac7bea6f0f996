//! Shards: `--shard K/N` runs the members whose index % N == K - 1 and writes a shard
//! folder (`shard.json`: the ensemble's context and which shard; `members.jsonl`: one
//! record per member, in member order). `merge` checks that the shards are of one ensemble
//! and complete, and joins their records in member order.

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::context::EnsembleContext;
use super::error::EnsembleError;
use super::member::MemberRecord;

pub const FORMAT: &str = "regpipe-ensemble-shard/1";
pub const SHARD_FILE: &str = "shard.json";
pub const RECORDS_FILE: &str = "members.jsonl";

/// Shard K of N (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// `K/N` with 1 <= K <= N.
    pub fn parse(text: &str) -> Result<Shard, EnsembleError> {
        let bad = || EnsembleError::BadShard { given: text.to_string() };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: u64 = k.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    pub fn contains(self, member: u64) -> bool {
        member % self.n == self.k - 1
    }

    /// The members of this shard among `members`.
    pub fn members(self, members: u64) -> impl Iterator<Item = u64> {
        (self.k - 1..members).step_by(self.n as usize)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardHeader {
    pub format: String,
    pub shard: Shard,
    pub members_in_shard: u64,
    pub context: EnsembleContext,
}

/// Writes records to `members.jsonl` as they come.
pub struct RecordWriter {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl RecordWriter {
    pub fn create(dir: &Path) -> Result<RecordWriter, EnsembleError> {
        let path = dir.join(RECORDS_FILE);
        let file = std::fs::File::create(&path).map_err(EnsembleError::io(&path, "create"))?;
        Ok(RecordWriter { out: std::io::BufWriter::new(file), path })
    }

    pub fn write(&mut self, record: &MemberRecord) -> Result<(), EnsembleError> {
        let line = serde_json::to_string(record).map_err(|e| EnsembleError::Io { path: self.path.clone(), action: "write", source: e.into() })?;
        writeln!(self.out, "{line}").map_err(EnsembleError::io(&self.path, "write"))
    }

    pub fn finish(mut self) -> Result<(), EnsembleError> {
        self.out.flush().map_err(EnsembleError::io(&self.path, "write"))
    }
}

pub fn header_json(header: &ShardHeader) -> Vec<u8> {
    let mut text = serde_json::to_string_pretty(header).unwrap_or_default();
    text.push('\n');
    text.into_bytes()
}

fn read_header(dir: &Path) -> Result<ShardHeader, EnsembleError> {
    let path = dir.join(SHARD_FILE);
    let bytes = std::fs::read(&path).map_err(|e| EnsembleError::BadShardDir {
        dir: dir.to_path_buf(),
        message: format!("cannot read {SHARD_FILE} ({e}): expected the output folder of `regpipe ensemble --shard K/N`"),
    })?;
    let header: ShardHeader = serde_json::from_slice(&bytes)
        .map_err(|e| EnsembleError::BadShardDir { dir: dir.to_path_buf(), message: format!("{SHARD_FILE}: {e}, expected a shard header") })?;
    if header.format != FORMAT {
        return Err(EnsembleError::BadShardDir { dir: dir.to_path_buf(), message: format!("{SHARD_FILE}: format `{}`, expected `{FORMAT}`", header.format) });
    }
    Ok(header)
}

fn read_records(dir: &Path, header: &ShardHeader) -> Result<Vec<MemberRecord>, EnsembleError> {
    let path = dir.join(RECORDS_FILE);
    let file =
        std::fs::File::open(&path).map_err(|e| EnsembleError::BadShardDir { dir: dir.to_path_buf(), message: format!("cannot read {RECORDS_FILE}: {e}") })?;
    let mut records = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(EnsembleError::io(&path, "read"))?;
        let bad = |message: String| EnsembleError::BadShardDir { dir: dir.to_path_buf(), message: format!("{RECORDS_FILE}: line {}: {message}", i + 1) };
        let record: MemberRecord = serde_json::from_str(&line).map_err(|e| bad(format!("{e}, expected a member record")))?;
        if !header.shard.contains(record.member) || record.member >= header.context.members {
            return Err(bad(format!("member {} does not belong to shard {}/{}", record.member, header.shard.k, header.shard.n)));
        }
        if record.variants.len() != header.context.variants.len() || record.verdicts.len() != header.context.conclusions.len() {
            return Err(bad("a record of another study (different variants or conclusions)".into()));
        }
        records.push(record);
    }
    if records.len() as u64 != header.members_in_shard {
        return Err(EnsembleError::BadShardDir {
            dir: dir.to_path_buf(),
            message: format!("{RECORDS_FILE} holds {} members, expected {} (an unfinished shard?)", records.len(), header.members_in_shard),
        });
    }
    Ok(records)
}

/// The context and every member's record, in member order, of a complete set of shards.
pub fn read_shards(dirs: &[PathBuf]) -> Result<(EnsembleContext, Vec<MemberRecord>), EnsembleError> {
    let Some(first_dir) = dirs.first() else {
        return Err(EnsembleError::Merge { message: "no shard folder given, expected one per shard".into() });
    };
    let first = read_header(first_dir)?;
    let n = first.shard.n;
    let mut seen: Vec<Option<&PathBuf>> = vec![None; n as usize];
    let mut all = Vec::new();
    for dir in dirs {
        let header = read_header(dir)?;
        if header.context.fingerprint != first.context.fingerprint || header.context != first.context {
            return Err(EnsembleError::Merge {
                message: format!(
                    "{} is a shard of ensemble `{}` (inputs {}), {} of `{}` (inputs {}): expected shards of one ensemble with the same inputs",
                    dir.display(),
                    header.context.id,
                    &header.context.fingerprint[..12.min(header.context.fingerprint.len())],
                    first_dir.display(),
                    first.context.id,
                    &first.context.fingerprint[..12.min(first.context.fingerprint.len())]
                ),
            });
        }
        if header.shard.n != n {
            return Err(EnsembleError::Merge {
                message: format!(
                    "{} is shard {}/{}, {} is shard {}/{}: expected one split",
                    dir.display(),
                    header.shard.k,
                    header.shard.n,
                    first_dir.display(),
                    first.shard.k,
                    n
                ),
            });
        }
        let slot = &mut seen[(header.shard.k - 1) as usize];
        if let Some(other) = slot {
            return Err(EnsembleError::Merge { message: format!("{} and {} are both shard {}/{n}", other.display(), dir.display(), header.shard.k) });
        }
        *slot = Some(dir);
        all.push(read_records(dir, &header)?);
    }
    let missing: Vec<String> = seen.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(k, _)| format!("{}/{n}", k + 1)).collect();
    if !missing.is_empty() {
        return Err(EnsembleError::Merge { message: format!("incomplete shard set: missing shard {}, expected all {n}", missing.join(", ")) });
    }
    let mut records: Vec<MemberRecord> = all.into_iter().flatten().collect();
    records.sort_by_key(|r| r.member);
    for (i, r) in records.iter().enumerate() {
        if r.member != i as u64 {
            return Err(EnsembleError::Merge { message: format!("member {i} is missing or repeated (found member {})", r.member) });
        }
    }
    if records.len() as u64 != first.context.members {
        return Err(EnsembleError::Merge { message: format!("the shards hold {} members, expected {}", records.len(), first.context.members) });
    }
    Ok((first.context, records))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_members_by_index_modulo_n() {
        let s = Shard::parse("2/3").unwrap();
        assert_eq!(s.members(8).collect::<Vec<_>>(), vec![1, 4, 7]);
        assert!(s.contains(4) && !s.contains(5));
        let all: u64 = (1..=3).map(|k| Shard { k, n: 3 }.members(8).count() as u64).sum();
        assert_eq!(all, 8);
        assert_eq!(Shard::parse("5/5").unwrap().members(3).count(), 0);
    }

    #[test]
    fn bad_shards_are_refused() {
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "-1/2", "1/2/3"] {
            let message = Shard::parse(bad).unwrap_err().to_string();
            assert!(message.contains(bad) && message.contains("expected K/N"), "{message}");
        }
    }
}
