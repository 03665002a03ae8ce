//! Everything the command line writes, written so that nothing panics and no file is half-written.
//!
//! - Standard output and error are written with `write!`, never `println!`: a reader that closed
//!   the pipe early (`| head`) ends the command quietly, and a full or failing stream is an error
//!   (status 1), never a panic.
//! - A file given with `-o` is written to a temporary file in the same folder and renamed over the
//!   path only once it is complete and flushed (and synced to the disk where it replaces a file, so
//!   that not even a power cut loses the old one) ([`Output`]): a failed run leaves an old file
//!   untouched and no temporary behind, and two runs writing the same path leave one of their
//!   outputs whole. A path that cannot be written at all (a missing folder, a read-only place) is
//!   the user's input: status 2, naming the path.
//! - A symbolic link is followed: the file it names is replaced, the link stays. A file that is
//!   replaced keeps its permissions. A path that is not a regular file (`/dev/null`, a FIFO, a
//!   terminal, `/dev/stdout`) is written in place: a rename would put a file where the device was.

use crate::Failure;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// Whether `e` is a reader closing the pipe early: not a failure.
pub fn closed_pipe(e: &io::Error) -> bool {
    e.kind() == io::ErrorKind::BrokenPipe
}

/// Writes `text` and a newline to standard output.
pub fn say(text: &str) -> Result<(), Failure> {
    closed_at_start()?;
    let mut out = io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if !closed_pipe(&e) => Err(Failure::Other(format!(
            "cannot write to standard output: {e}"
        ))),
        _ => Ok(()),
    }
}

/// A failure where standard output was closed when the process started (`>&-`): what is written
/// there would be lost, so it is an error as any write that fails is (status 1).
fn closed_at_start() -> Result<(), Failure> {
    if crate::closed_stdout::closed() {
        return Err(Failure::Other(
            "cannot write to standard output: it was closed when the command started".into(),
        ));
    }
    Ok(())
}

/// Writes `text` and a newline to standard error, its control characters escaped
/// ([`escape_controls`]); `false` where that failed (a closed pipe included: whoever reads the
/// errors should see them).
pub fn warn(text: &str) -> bool {
    let mut err = io::stderr().lock();
    writeln!(err, "{}", escape_controls(text))
        .and_then(|()| err.flush())
        .is_ok()
}

/// `text` with every control character but the newline written as Rust writes it in a string
/// (`\u{1b}`, `\t`): a message quotes file names, keys and values from files, and a terminal must
/// not take an escape sequence from one for an instruction. Other text, non-ASCII included, is
/// kept as it is.
pub fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(|c| c.is_control() && c != '\n') {
        return text.into();
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if c.is_control() && c != '\n' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out.into()
}

/// A temporary file's name beside `path`: hidden, unique to this process and call, and with 64
/// random bits, so that nobody can plant a file or link at it beforehand.
fn temporary_name(path: &Path) -> PathBuf {
    use std::hash::{BuildHasher, Hasher};
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    // `RandomState` is seeded from the operating system's randomness, differently per process.
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u32(n);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!(
        ".{name}.{}.{n}.{:016x}.tmp",
        std::process::id(),
        h.finish()
    ))
}

/// The temporaries this process has open: what a SIGINT or SIGTERM removes before it ends the
/// process ([`remove_temporaries_on_signal`]).
static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes every live temporary on SIGINT and SIGTERM, then exits with status 130 (the shell's
/// status for an interrupted command). Installed once, at the start of `main`.
pub fn remove_temporaries_on_signal() {
    // Without a handler the signal still ends the process; only the clean-up is lost, so a
    // failure to install one is not worth refusing to run.
    let _ = ctrlc::set_handler(|| {
        let live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
        for p in live.iter() {
            let _ = std::fs::remove_file(p);
        }
        std::process::exit(130);
    });
}

/// A temporary file beside `path`, created exclusively (`create_new`: it never opens an existing
/// file, nor follows a link planted at its name), registered for removal on a signal.
fn create_temporary(path: &Path) -> io::Result<(File, Temporary)> {
    loop {
        let name = temporary_name(path);
        // Registered before it exists, so that a signal between the two cannot leave it behind.
        LIVE.lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(name.clone());
        let temporary = Temporary(Some(name));
        let opened = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(temporary.path());
        match opened {
            Ok(file) => return Ok((file, temporary)),
            // Someone else's file at a random name: take another (dropping this one must not
            // remove theirs).
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => temporary.forget(),
            Err(e) => {
                temporary.forget();
                return Err(e);
            }
        }
    }
}

/// A temporary file that is removed when dropped, unless it was renamed into place.
pub struct Temporary(Option<PathBuf>);

impl Temporary {
    /// The temporary's path (until it is renamed or removed).
    fn path(&self) -> &Path {
        self.0.as_deref().expect("a live temporary")
    }

    /// No longer ours to remove: renamed into place, or never created.
    fn forget(mut self) {
        if let Some(p) = self.0.take() {
            unregister(&p);
        }
    }
}

/// Takes `p` off the list a signal removes.
fn unregister(p: &Path) {
    let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(i) = live.iter().position(|q| q == p) {
        live.swap_remove(i);
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_file(&p);
            unregister(&p);
        }
    }
}

/// Where a command's output goes: a file written atomically, or standard output.
pub enum Output {
    /// The temporary file (removed if the output is dropped unfinished), the file it becomes
    /// (`path` with its symbolic links followed), and the path as the user gave it.
    File {
        writer: BufWriter<File>,
        temporary: Temporary,
        target: PathBuf,
        path: PathBuf,
        /// Whether a file is replaced: its new content is then synced to the disk before the
        /// rename, so that not even a power cut can leave neither the old file nor the new.
        replaces: bool,
    },
    /// Something that is not a regular file (a device, a FIFO), written in place.
    Direct {
        writer: BufWriter<File>,
        path: PathBuf,
    },
    /// Standard output.
    Stdout(BufWriter<io::StdoutLock<'static>>),
}

/// Whether `path` names a folder rather than a file: empty, ending in a separator, `.` or `..`
/// (`trail.csv/`, which `Path` would read as `trail.csv`), or a folder that exists.
fn names_a_folder(path: &Path) -> bool {
    let bytes = path.as_os_str().as_encoded_bytes();
    let last = bytes
        .rsplit(|&b| std::path::is_separator(b as char))
        .next()
        .unwrap_or_default();
    matches!(last, b"" | b"." | b"..") || path.is_dir()
}

/// `-o PATH` as the command line reads it: a path that names a folder is refused there, before
/// any work (status 2), not by the rename at the end of it.
pub fn output_parser() -> impl clap::builder::TypedValueParser<Value = PathBuf> {
    use clap::builder::TypedValueParser;
    clap::builder::PathBufValueParser::new().try_map(|p| {
        if names_a_folder(&p) {
            Err("it names a folder; name a file to write")
        } else {
            Ok(p)
        }
    })
}

/// The file a path names once symbolic links are followed (a dangling link: where it points), so
/// that the temporary goes beside it and the rename replaces it, not the link.
fn target(path: &Path) -> PathBuf {
    if let Ok(real) = std::fs::canonicalize(path) {
        return real;
    }
    let mut p = path.to_path_buf();
    // A dangling link (or a chain of them) names a file that does not exist yet.
    for _ in 0..40 {
        match std::fs::read_link(&p) {
            Ok(link) if link.is_absolute() => p = link,
            Ok(link) => p = p.parent().unwrap_or(Path::new("")).join(link),
            Err(_) => break,
        }
    }
    p
}

impl Output {
    /// Opens `path` for writing (through a temporary beside it), or standard output.
    pub fn open(path: Option<&Path>) -> Result<Output, Failure> {
        let Some(path) = path else {
            closed_at_start()?;
            return Ok(Output::Stdout(BufWriter::new(io::stdout().lock())));
        };
        let cannot = |e: io::Error| {
            Failure::Input(format!("-o {}: cannot write there: {e}", path.display()))
        };
        if names_a_folder(path) {
            return Err(Failure::Input(format!(
                "-o {}: is a folder; name a file to write",
                path.display()
            )));
        }
        let existing = match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => {
                return Err(Failure::Input(format!(
                    "-o {}: is a folder; name a file to write",
                    path.display()
                )));
            }
            Ok(m) if !m.is_file() => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(cannot)?;
                return Ok(Output::Direct {
                    writer: BufWriter::with_capacity(1 << 20, file),
                    path: path.to_path_buf(),
                });
            }
            Ok(m) => Some(m.permissions()),
            Err(e) if e.kind() == io::ErrorKind::NotFound => None,
            Err(e) => return Err(cannot(e)),
        };
        let target = target(path);
        let (file, temporary) = create_temporary(&target).map_err(cannot)?;
        if let Some(permissions) = &existing {
            file.set_permissions(permissions.clone()).map_err(cannot)?;
        }
        Ok(Output::File {
            writer: BufWriter::with_capacity(1 << 20, file),
            temporary,
            target,
            path: path.to_path_buf(),
            replaces: existing.is_some(),
        })
    }

    /// The stream to write to.
    pub fn writer(&mut self) -> &mut dyn Write {
        match self {
            Output::File { writer, .. } | Output::Direct { writer, .. } => writer,
            Output::Stdout(w) => w,
        }
    }

    /// Ends the output with the result of writing it: on success the file is flushed (and, where
    /// it replaces one, synced) and renamed into place; on any failure the temporary is removed and the old file, if any, is
    /// as it was. A closed pipe on standard output is a quiet success.
    pub fn finish(self, written: io::Result<()>) -> Result<(), Failure> {
        match self {
            Output::Stdout(mut w) => match written.and_then(|()| w.flush()) {
                Err(e) if !closed_pipe(&e) => {
                    Err(Failure::Other(format!("cannot write the output: {e}")))
                }
                _ => Ok(()),
            },
            // A FIFO whose reader left is a closed pipe, as on standard output.
            Output::Direct { mut writer, path } => match written.and_then(|()| writer.flush()) {
                Err(e) if !closed_pipe(&e) => Err(Failure::Other(format!(
                    "cannot write {}: {e}",
                    path.display()
                ))),
                _ => Ok(()),
            },
            Output::File {
                writer,
                temporary,
                target,
                path,
                replaces,
            } => {
                let done = written.and_then(|()| {
                    let file = writer.into_inner().map_err(|e| e.into_error())?;
                    // A new file has nothing to lose, and a sync costs about a second a GB.
                    if replaces {
                        file.sync_all()?;
                    }
                    drop(file);
                    std::fs::rename(temporary.path(), &target)?;
                    temporary.forget();
                    Ok(())
                });
                // On failure `temporary` goes with its file.
                done.map_err(|e| {
                    Failure::Other(format!(
                        "cannot write {}: {e}; it is left as it was",
                        path.display()
                    ))
                })
            }
        }
    }
}

/// Writes a whole file at `path` atomically, with `write` producing its bytes.
pub fn write_file(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), Failure> {
    let mut out = Output::open(Some(path))?;
    let written = write(out.writer());
    out.finish(written)
}

/// Writes `image` as a PNG at `path`, atomically.
pub fn write_png(path: &Path, image: &image::RgbaImage) -> Result<(), Failure> {
    use image::ImageEncoder;
    write_file(path, |w| {
        image::codecs::png::PngEncoder::new(w)
            .write_image(
                image.as_raw(),
                image.width(),
                image.height(),
                image::ExtendedColorType::Rgba8,
            )
            .map_err(io::Error::other)
    })
}

#[cfg(test)]
mod tests {
    //! A PNG goes through [`write_file`] as every `-o` does; tests/hostile.rs makes a CSV's write
    //! fail under `ulimit -f`, which cannot reach a PNG here: lavapipe keeps device memory in
    //! files of its own, and the limit ends the render with SIGBUS before the PNG is written. So the
    //! failing writer is made here.
    use super::*;

    fn folder(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("matspline-io-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_write_that_fails_midway_keeps_the_old_file_and_leaves_no_temporary() {
        let d = folder("midway");
        let old = d.join("old.png");
        std::fs::write(&old, b"an old picture").unwrap();
        let r = write_file(&old, |w| {
            w.write_all(&[0x89; 4 << 20])?;
            Err(io::Error::new(io::ErrorKind::StorageFull, "no space left"))
        });
        let Err(Failure::Other(e)) = r else {
            panic!("not a failure")
        };
        assert!(
            e.contains("left as it was") && e.contains("no space left"),
            "{e}"
        );
        assert_eq!(std::fs::read(&old).unwrap(), b"an old picture");
        assert_eq!(names(&d), ["old.png"]);
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn a_png_replaces_the_old_file_whole() {
        let d = folder("png");
        let old = d.join("old.png");
        std::fs::write(&old, b"an old picture").unwrap();
        let image = image::RgbaImage::from_pixel(33, 17, image::Rgba([1, 2, 3, 255]));
        write_png(&old, &image).unwrap();
        let back = image::open(&old).unwrap().into_rgba8();
        assert_eq!(back, image);
        assert_eq!(names(&d), ["old.png"]);
        std::fs::remove_dir_all(d).unwrap();
    }
}
