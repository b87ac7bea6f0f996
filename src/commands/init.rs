//! `regpipe init <dataset-dir>`: draft a commented experiment file from a dataset folder
//! (SPEC §17), check it as `regpipe check` would, and write it without overwriting.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Component, Path, PathBuf};

use crate::commands::check::flipped_least_squares;
use crate::data::Dataset;
use crate::error::Error;
use crate::experiment::draft::{Draft, DraftError, DraftOptions, render};
use crate::experiment::load_plan;
use crate::registration::orientation::groups;

#[derive(Debug, Clone, Default)]
pub struct InitOptions {
    pub draft: DraftOptions,
    /// Default: `experiments/<id>.toml` under the current directory.
    pub out: Option<PathBuf>,
    pub force: bool,
}

fn io(context: String) -> impl FnOnce(std::io::Error) -> Error {
    move |source| Error::Io { context, source }
}

pub fn run(dataset_dir: &Path, options: &InitOptions) -> Result<String, Error> {
    let dataset = Dataset::load(dataset_dir, None)?;
    for warning in &dataset.warnings {
        eprintln!("warning: {warning}");
    }
    let dataset_abs = std::fs::canonicalize(dataset_dir).map_err(io(format!("{}: cannot resolve the path", dataset_dir.display())))?;
    let name = dataset_abs.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    // Draft before touching the file system, so that a refused dataset writes nothing.
    let draft = Draft::new(&dataset, &name, &options.draft)?;
    let out = options.out.clone().unwrap_or_else(|| Path::new("experiments").join(format!("{}.toml", draft.id)));
    if out.is_dir() {
        return Err(DraftError::OutputIsFolder { path: out }.into());
    }
    if out.exists() && !options.force {
        return Err(DraftError::Exists { path: out }.into());
    }
    let folder = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&folder).map_err(io(format!("{}: cannot create the folder", folder.display())))?;
    let folder_abs = std::fs::canonicalize(&folder).map_err(io(format!("{}: cannot resolve the path", folder.display())))?;
    let relative = relative_path(&folder_abs, &dataset_abs);
    let dataset_ref = relative.to_str().ok_or_else(|| DraftError::NonUtf8Path { path: dataset_abs.clone() })?.to_string();
    let text = render(&draft, &dataset_ref);

    let file_name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| format!("{}.toml", draft.id));
    let temp = folder.join(format!(".{file_name}.{}.tmp", std::process::id()));
    let written = write_checked(&temp, &out, &text, dataset_dir, options.force);
    if temp.exists() {
        let _ = std::fs::remove_file(&temp);
    }
    let variants = written?;

    let mut report = String::new();
    let sweeps = if draft.sweep_sizes.is_some() { "a least-squares sweep" } else { "no sweep" };
    let _ = writeln!(report, "wrote {} ({variants} variants, {sweeps})", out.display());
    let _ = writeln!(report, "next: regpipe run {}", shell_word(&out.display().to_string()));
    Ok(report)
}

/// Writes `text` to `temp`, resolves it as `regpipe check` would, then moves it to `out`
/// (replacing a file there only with `force`). Returns the number of variants.
fn write_checked(temp: &Path, out: &Path, text: &str, dataset_dir: &Path, force: bool) -> Result<usize, Error> {
    let mut file = std::fs::File::create(temp).map_err(io(format!("{}: cannot create", temp.display())))?;
    file.write_all(text.as_bytes()).and_then(|()| file.sync_all()).map_err(io(format!("{}: cannot write", temp.display())))?;
    drop(file);
    let plan = match load_plan(temp) {
        Ok(plan) => plan,
        Err(e) if e.is_input_error() => {
            let message = e.to_string().replace(&temp.display().to_string(), &out.display().to_string());
            return Err(DraftError::FailsCheck { dataset: dataset_dir.to_path_buf(), message }.into());
        }
        Err(e) => return Err(e.into()),
    };
    for group in groups(&flipped_least_squares(&plan)) {
        eprintln!("warning: in the least-squares fit of each variant's training seatings, {}", group.sentence());
    }
    if force {
        std::fs::rename(temp, out).map_err(io(format!("{}: cannot write", out.display())))?;
        return Ok(plan.variants.len());
    }
    // A hard link never replaces a file that appeared since the check above.
    match std::fs::hard_link(temp, out) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => return Err(DraftError::Exists { path: out.to_path_buf() }.into()),
        Err(_) if out.exists() => return Err(DraftError::Exists { path: out.to_path_buf() }.into()),
        // A file system without hard links: the check above has to do.
        Err(_) => std::fs::rename(temp, out).map_err(io(format!("{}: cannot write", out.display())))?,
    }
    Ok(plan.variants.len())
}

/// The path from folder `from` to `to`, both absolute and without `..`: `../raw-data/x`.
pub fn relative_path(from: &Path, to: &Path) -> PathBuf {
    let from: Vec<Component> = from.components().collect();
    let to: Vec<Component> = to.components().collect();
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    let mut path = PathBuf::new();
    for _ in common..from.len() {
        path.push("..");
    }
    for c in &to[common..] {
        path.push(c.as_os_str());
    }
    if path.as_os_str().is_empty() { PathBuf::from(".") } else { path }
}

/// `word` as one shell word: as it is when it needs no quoting, else in single quotes.
fn shell_word(word: &str) -> String {
    if !word.is_empty() && word.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+:@%=,".contains(c)) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths_climb_to_the_common_folder() {
        assert_eq!(relative_path(Path::new("/w/experiments"), Path::new("/w/raw-data/x")), PathBuf::from("../raw-data/x"));
        assert_eq!(relative_path(Path::new("/w"), Path::new("/w/raw-data/x")), PathBuf::from("raw-data/x"));
        assert_eq!(relative_path(Path::new("/w/a/b"), Path::new("/w")), PathBuf::from("../.."));
        assert_eq!(relative_path(Path::new("/w/x"), Path::new("/w/x")), PathBuf::from("."));
        assert_eq!(relative_path(Path::new("/tmp/e"), Path::new("/w/d")), PathBuf::from("../../w/d"));
    }

    #[test]
    fn shell_words_are_quoted_when_needed() {
        assert_eq!(shell_word("experiments/crpi-ur5.toml"), "experiments/crpi-ur5.toml");
        assert_eq!(shell_word("my cell.toml"), "'my cell.toml'");
        assert_eq!(shell_word("it's.toml"), "'it'\\''s.toml'");
    }
}
