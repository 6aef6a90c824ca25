//! Files the stack writes (maps, graphs, checkpoints): written atomically, and, when a
//! peer names them, only inside a configured directory.
//!
//! [`write_atomic`] writes a temporary file beside the target, syncs it, renames it over
//! the target and syncs the directory, so a reader (or a restart after a crash) sees the
//! old file or the new one, never a part. [`name_inside`] turns a name that came from
//! outside (a service request) into a path inside a directory, refusing absolute paths,
//! `..` and overlong names with the reason.

use std::fs;
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};

/// Longest name [`name_inside`] accepts (bytes).
pub const MAX_NAME: usize = 200;

/// Writes `bytes` to `path` atomically (see the module docs). The temporary file is
/// `.<name>.tmp<pid>` in the same directory and is removed on failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no file name"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)?;
        // The rename itself is durable once the directory is synced (not supported on
        // every platform and file system: best effort).
        if let Ok(d) = fs::File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Why a requested name was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refused(pub String);

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Refused {}

/// `dir` joined with `name`, a relative name from outside (a service request): refused if
/// empty, longer than [`MAX_NAME`] bytes, absolute, or with a `..` component (or any
/// component that is not a plain name), so the result always lies inside `dir`. Plain
/// subdirectories (`run3/robot1`) are allowed; they must exist.
pub fn name_inside(dir: &Path, name: &str) -> Result<PathBuf, Refused> {
    if name.is_empty() {
        return Err(Refused("an empty name".into()));
    }
    if name.len() > MAX_NAME {
        return Err(Refused(format!(
            "a name of {} bytes (at most {MAX_NAME})",
            name.len()
        )));
    }
    if name.contains('\0') {
        return Err(Refused("a name with a NUL byte".into()));
    }
    let p = Path::new(name);
    if p.is_absolute() || name.starts_with('/') || name.starts_with('\\') {
        return Err(Refused(format!(
            "an absolute path ('{name}'): names are relative to {}",
            dir.display()
        )));
    }
    for c in p.components() {
        match c {
            Component::Normal(_) => {}
            Component::CurDir => {}
            Component::ParentDir => {
                return Err(Refused(format!(
                    "'..' in '{name}': names stay inside {}",
                    dir.display()
                )))
            }
            _ => return Err(Refused(format!("'{name}' is not a relative name"))),
        }
    }
    if p.file_name().is_none() {
        return Err(Refused(format!("'{name}' names no file")));
    }
    Ok(dir.join(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("multibot-files-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_atomic_write_replaces_the_file_and_leaves_nothing_else() {
        let d = scratch("atomic");
        let p = d.join("map.pgm");
        write_atomic(&p, b"old").unwrap();
        write_atomic(&p, b"new contents").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new contents");
        let names: Vec<_> = fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("map.pgm")]);
        // A directory that does not exist: an error, and no temporary file anywhere.
        assert!(write_atomic(&d.join("missing/map.pgm"), b"x").is_err());
        assert!(write_atomic(Path::new("/"), b"x").is_err());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn names_from_outside_stay_inside_the_directory() {
        let d = Path::new("/srv/maps");
        assert_eq!(
            name_inside(d, "robot1").unwrap(),
            PathBuf::from("/srv/maps/robot1")
        );
        assert_eq!(
            name_inside(d, "run3/robot1").unwrap(),
            PathBuf::from("/srv/maps/run3/robot1")
        );
        for bad in [
            "",
            "/etc/multibot_probe_map",
            "../x",
            "a/../../x",
            "a/..",
            "..",
            ".",
            "./",
        ] {
            let e = name_inside(d, bad).unwrap_err();
            assert!(!e.0.is_empty(), "{bad}");
        }
        assert!(name_inside(d, "/etc/x").unwrap_err().0.contains("absolute"));
        assert!(name_inside(d, "../x").unwrap_err().0.contains(".."));
        let long = "x".repeat(MAX_NAME + 1);
        assert!(name_inside(d, &long).unwrap_err().0.contains("bytes"));
        assert!(name_inside(d, &"x".repeat(MAX_NAME)).is_ok());
    }
}
