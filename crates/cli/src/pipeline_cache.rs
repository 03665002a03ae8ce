//! Compiled pipelines kept between runs: the driver's pipeline cache, saved in the user's cache folder.
//!
//! Where the device has `Features::PIPELINE_CACHE` (wgpu offers it on Vulkan, lavapipe included),
//! the GPU commands compile their pipelines through a [`wgpu::PipelineCache`] made from the data
//! the last run saved, and save it again when it has grown. The file is
//! `$XDG_CACHE_HOME/matspline/<version>/<key>.pipelines` (`~/.cache` where `XDG_CACHE_HOME` is
//! unset or relative), `<key>` wgpu's name for the adapter's cache ([`pipeline_cache_key`]): one
//! file per matspline version and adapter, and a driver update is caught by wgpu's own header.
//!
//! wgpu checks its header (its own format, the adapter, the driver) but not the bytes after it,
//! which it hands to the driver as they are. So the file wraps them in a header of ours, a magic,
//! a format version, their length and their CRC-32: a file cut short, grown or damaged is ignored
//! and replaced. A cache is only ever speed: one that cannot be read, made or written costs the
//! run its compilation, never its result, and deleting the file or the folder is always safe.
//! It is written to a temporary file in its folder and renamed, so that runs at once each leave a
//! whole file.
//!
//! [`pipeline_cache_key`]: matspline::wgpu::util::pipeline_cache_key

use matspline::gpu::TessellatorOptions;
use matspline::gpu::headless::Headless;
use matspline::wgpu;
use std::path::{Path, PathBuf};

/// The start of every file.
const MAGIC: &[u8; 8] = b"mspline\0";
/// The file's layout, after the magic.
const FORMAT: u32 = 1;
/// The magic, the format, the data's CRC-32 and its length.
const HEADER: usize = 8 + 4 + 4 + 8;
/// The largest file read: a cache is megabytes, and a larger file is not ours.
const MAX_BYTES: u64 = 256 << 20;

/// A pipeline cache and where it is kept.
pub struct Kept {
    cache: Option<(wgpu::PipelineCache, PathBuf)>,
    /// The CRC-32 and length of the data read, to save only what changed.
    read: Option<(u32, usize)>,
}

impl Kept {
    /// The cache of `gpu`'s adapter, made from the data the last run saved where it is whole;
    /// nothing where the device has no pipeline cache or the user has no cache folder.
    pub fn open(gpu: &Headless) -> Kept {
        let none = Kept {
            cache: None,
            read: None,
        };
        if !gpu
            .device
            .features()
            .contains(wgpu::Features::PIPELINE_CACHE)
        {
            return none;
        }
        let (Some(folder), Some(key)) = (folder(), wgpu::util::pipeline_cache_key(&gpu.info))
        else {
            return none;
        };
        let path = folder
            .join(env!("CARGO_PKG_VERSION"))
            .join(format!("{key}.pipelines"));
        let data = std::fs::read(&path).ok().and_then(|bytes| unwrap(&bytes));
        let read = data.as_deref().map(|d| (crc32fast::hash(d), d.len()));
        let cache = make(&gpu.device, data.as_deref());
        crate::timings::phase(if read.is_some() {
            "read the pipeline cache"
        } else {
            "made an empty pipeline cache"
        });
        Kept {
            cache: Some((cache, path)),
            read,
        }
    }

    /// `options` with this cache.
    pub fn options(&self, options: TessellatorOptions) -> TessellatorOptions {
        let mut options = options;
        options.pipeline_cache = self.cache.as_ref().map(|(c, _)| c.clone());
        options
    }

    /// Keeps the cache for the next run, written where its data changed since it was read; errors are ignored (the next
    /// run compiles again).
    pub fn keep(self) {
        let Some((cache, path)) = self.cache else {
            return;
        };
        let Some(data) = cache.get_data() else {
            return;
        };
        if data.is_empty() || self.read == Some((crc32fast::hash(&data), data.len())) {
            return;
        }
        let _ = write(&path, &data);
        crate::timings::phase("saved the pipeline cache");
    }
}

/// The user's cache folder for matspline: `$XDG_CACHE_HOME/matspline`, or `$HOME/.cache/matspline`.
fn folder() -> Option<PathBuf> {
    let absolute = |name| {
        std::env::var_os(name)
            .map(PathBuf::from)
            .filter(|p| p.is_absolute())
    };
    let base = absolute("XDG_CACHE_HOME").or_else(|| absolute("HOME").map(|h| h.join(".cache")))?;
    Some(base.join("matspline"))
}

/// A cache made from `data` (none: an empty one). With `fallback`, data the driver or wgpu
/// refuses (another driver's, an older wgpu's) makes an empty cache rather than an error.
// `create_pipeline_cache` is `unsafe` because the driver trusts the data after wgpu's header.
// The data is what `PipelineCache::get_data` returned on an earlier run with this adapter, read
// back only when its length and CRC-32 match what was written (`unwrap`), and wgpu checks its
// header names this adapter, driver and wgpu format before the driver sees it.
#[allow(unsafe_code)]
fn make(device: &wgpu::Device, data: Option<&[u8]>) -> wgpu::PipelineCache {
    // SAFETY: see above: the bytes are ours, whole, and for this adapter and driver.
    unsafe {
        device.create_pipeline_cache(&wgpu::PipelineCacheDescriptor {
            label: Some("matspline pipelines"),
            data,
            fallback: true,
        })
    }
}

/// The data of a file's bytes, where its header is ours and its data whole.
fn unwrap(bytes: &[u8]) -> Option<Vec<u8>> {
    if bytes.len() < HEADER || bytes.len() as u64 > MAX_BYTES || &bytes[..8] != MAGIC {
        return None;
    }
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let length = u64::from_le_bytes(bytes[16..24].try_into().expect("8 bytes"));
    let data = &bytes[HEADER..];
    let whole =
        word(8) == FORMAT && length == data.len() as u64 && word(12) == crc32fast::hash(data);
    whole.then(|| data.to_vec())
}

/// `data` with our header.
fn wrap(data: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(HEADER + data.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT.to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(data).to_le_bytes());
    bytes.extend_from_slice(&(data.len() as u64).to_le_bytes());
    bytes.extend_from_slice(data);
    bytes
}

/// Writes `data` to `path` whole, as every output is written ([`crate::io::write_file`]: an
/// exclusive temporary beside it, removed on failure and on Ctrl-C, renamed over it when complete).
fn write(path: &Path, data: &[u8]) -> Result<(), crate::Failure> {
    let folder = path
        .parent()
        .ok_or_else(|| crate::bad("a cache path without a folder"))?;
    std::fs::create_dir_all(folder)
        .map_err(|e| crate::bad(format!("{}: {e}", folder.display())))?;
    crate::io::write_file(path, |w| w.write_all(&wrap(data)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_data_reads_back_and_damaged_data_does_not() {
        let data: Vec<u8> = (0..1000u32).map(|i| (i * 7 % 251) as u8).collect();
        let bytes = wrap(&data);
        assert_eq!(unwrap(&bytes).as_deref(), Some(&data[..]));
        // Cut short, grown, one bit flipped in the data, another format, not ours.
        assert_eq!(unwrap(&bytes[..bytes.len() - 1]), None);
        assert_eq!(unwrap(&[&bytes[..], &[0]].concat()), None);
        let mut flipped = bytes.clone();
        flipped[HEADER + 500] ^= 4;
        assert_eq!(unwrap(&flipped), None);
        let mut format = bytes.clone();
        format[8] = 2;
        assert_eq!(unwrap(&format), None);
        assert_eq!(unwrap(b"mspline"), None);
        assert_eq!(unwrap(&data), None);
    }

    #[test]
    fn a_file_is_written_whole_and_replaced() {
        let folder = std::env::temp_dir().join(format!("matspline-cache-{}", std::process::id()));
        let path = folder.join("v").join("key.pipelines");
        write(&path, b"first").unwrap();
        write(&path, b"second").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(unwrap(&bytes).as_deref(), Some(&b"second"[..]));
        // No temporary is left beside it.
        assert_eq!(
            std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
            1
        );
        std::fs::remove_dir_all(&folder).unwrap();
    }
}
