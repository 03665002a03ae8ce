//! The capped layer reader ([`CappedResolver`]): every layer of a stage read from a regular file, within one budget for the whole stage.
//!
//! openusd reads each layer (the root, its sublayers, references and payloads, and entries of a
//! `.usdz` package) through its resolver's `open_asset`. Its default one opens whatever the path
//! names and reads all of it: a FIFO blocks for ever, `/dev/zero` never ends, a sparse 2 GiB
//! sublayer takes 2 GiB. This one delegates resolution (where a layer is) to openusd's
//! [`DefaultResolver`] and does the reading itself:
//!
//! - only a regular file is opened (checked before opening, since opening a FIFO blocks, then
//!   opened without blocking and checked again);
//! - the stage has one budget of bytes, shared by all its layers: a layer is read only as far as
//!   what is left of it, and a layer read twice (openusd re-opens some) is counted once, as is a
//!   `.usdz` package however many of its entries are read;
//! - a `.usdz` entry is read only if it is stored uncompressed and its declared sizes fit.
//!
//! Every refusal is an `io::Error` whose message says why; openusd carries it into its
//! composition error for the arc, which [`super::arcs`] turns into ours.

use openusd::ar::{self, Asset, DefaultResolver, ResolvedPath, Resolver};
use std::collections::HashMap;
use std::fs::{File, Metadata};
use std::io::{self, Cursor, Read};
use std::path::Path;
use std::sync::Mutex;

/// openusd's resolution, matspline's reading ([module documentation](self)).
pub(super) struct CappedResolver {
    inner: DefaultResolver,
    budget: Mutex<Budget>,
}

/// What is left of a stage's bytes, and what each layer already took.
struct Budget {
    /// The whole budget, for messages.
    total: u64,
    /// Not yet taken.
    left: u64,
    /// The bytes each resolved layer was charged, so that reading it again costs nothing more.
    taken: HashMap<String, u64>,
}

impl CappedResolver {
    /// A resolver whose layers together may be at most `total` bytes.
    pub(super) fn new(total: u64) -> Self {
        Self {
            inner: DefaultResolver::new(),
            budget: Mutex::new(Budget {
                total,
                left: total,
                taken: HashMap::new(),
            }),
        }
    }

    /// The most bytes the layer at `key` may have: what it already took and what is left.
    fn allowance(&self, key: &str) -> u64 {
        let b = self.lock();
        b.left
            .saturating_add(b.taken.get(key).copied().unwrap_or(0))
    }

    /// Charges `key` for `bytes`, at most its [`allowance`](Self::allowance).
    fn charge(&self, key: &str, bytes: u64) {
        let mut b = self.lock();
        let before = b.taken.get(key).copied().unwrap_or(0);
        if bytes > before {
            b.left = b.left.saturating_sub(bytes - before);
            b.taken.insert(key.to_string(), bytes);
        }
    }

    /// The refusal of a layer of more than `allowance` bytes.
    fn too_large(&self, allowance: u64) -> io::Error {
        let total = self.lock().total;
        refusal(format!(
            "it is larger than the {allowance} bytes left of the stage's read budget of \
             {total} bytes (all its layers together)"
        ))
    }

    /// The budget, even where a thread that held it panicked (its numbers are still whole).
    fn lock(&self) -> std::sync::MutexGuard<'_, Budget> {
        self.budget.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// A plain file, read whole within the budget.
    fn read_file(&self, path: &Path, key: &str) -> io::Result<Vec<u8>> {
        let allowance = self.allowance(key);
        let file = open_regular(path)?;
        if file.metadata()?.len() > allowance {
            return Err(self.too_large(allowance));
        }
        let mut bytes = Vec::new();
        file.take(allowance.saturating_add(1))
            .read_to_end(&mut bytes)?;
        if bytes.len() as u64 > allowance {
            return Err(self.too_large(allowance));
        }
        self.charge(key, bytes.len() as u64);
        Ok(bytes)
    }

    /// The entry `inner` of the `.usdz` package at `package`, read within the budget. The
    /// package is charged for its whole size, once (under the same key as when openusd reads
    /// it whole to list its entries): its entries are within it.
    fn read_entry(&self, package: &str, inner: &str) -> io::Result<Vec<u8>> {
        if ar::is_package_relative_path(inner) {
            return Err(refusal(format!(
                "`{}` is a package inside a package, which is not read",
                inner.escape_debug()
            )));
        }
        let allowance = self.allowance(package);
        let file = open_regular(Path::new(package))?;
        let size = file.metadata()?.len();
        if size > allowance {
            return Err(self.too_large(allowance));
        }
        let bytes = ar::read_package_entry(file, inner, allowance)?;
        self.charge(package, size);
        Ok(bytes)
    }
}

impl Resolver for CappedResolver {
    fn create_identifier(&self, asset_path: &str, anchor: Option<&ResolvedPath>) -> String {
        self.inner.create_identifier(asset_path, anchor)
    }

    fn resolve(&self, asset_path: &str) -> Option<ResolvedPath> {
        self.inner.resolve(asset_path)
    }

    fn resolve_for_new_asset(&self, asset_path: &str) -> Option<ResolvedPath> {
        self.inner.resolve_for_new_asset(asset_path)
    }

    fn open_asset(&self, resolved: &ResolvedPath) -> io::Result<Box<dyn Asset>> {
        let key = resolved.to_string_lossy().into_owned();
        let bytes = match ar::split_package_relative_path_outer(&key) {
            Some((package, inner)) if ar::is_package_relative_path(&key) => {
                self.read_entry(&package, &inner)?
            }
            _ => self.read_file(resolved, &key)?,
        };
        Ok(Box::new(Cursor::new(bytes)))
    }

    fn identity(&self) -> String {
        self.inner.identity()
    }
}

/// Opens `path` for reading if it is a regular file (symbolic links followed), without
/// blocking: a FIFO's `open` waits for a writer, so the kind is checked before opening, and again
/// on what was opened (the path may have changed in between).
fn open_regular(path: &Path) -> io::Result<File> {
    regular(&std::fs::metadata(path)?)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    regular(&file.metadata()?)?;
    Ok(file)
}

/// `Ok` for a regular file; otherwise the refusal that names what it is.
fn regular(meta: &Metadata) -> io::Result<()> {
    if meta.is_file() {
        return Ok(());
    }
    let kind = if meta.is_dir() {
        "a folder"
    } else {
        special_kind(meta)
    };
    Err(refusal(format!("it is {kind}, not a regular file")))
}

/// What a file that is neither a regular file nor a folder is.
#[cfg(unix)]
fn special_kind(meta: &Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

/// What a file that is neither a regular file nor a folder is.
#[cfg(not(unix))]
fn special_kind(_meta: &Metadata) -> &'static str {
    "a special file"
}

/// A layer refused, and why.
fn refusal(why: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, why)
}
