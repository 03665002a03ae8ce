//! wgpu's error scopes, popped without blocking: an error is returned at once where the backend
//! has it (native backends always do), or by the next call to the object that made the scope.
//!
//! `ErrorScopeGuard::pop` returns a future. Blocking on it (`pollster::block_on`) is what a browser
//! cannot do, so a scope here is polled once, with a waker that does nothing; a future that is not
//! ready yet is kept in a [`Deferred`] and polled again at the start of the object's next call.

use super::GpuError;
use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};

#[cfg(not(target_arch = "wasm32"))]
type PopFuture = Pin<Box<dyn Future<Output = Option<wgpu::Error>> + Send>>;
#[cfg(target_arch = "wasm32")]
type PopFuture = Pin<Box<dyn Future<Output = Option<wgpu::Error>>>>;

/// Scopes whose errors were not known when they were popped.
#[derive(Clone, Default)]
pub(crate) struct Deferred(Arc<Mutex<Vec<PopFuture>>>);

impl std::fmt::Debug for Deferred {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pending = self.0.lock().map_or(0, |v| v.len());
        f.debug_struct("Deferred")
            .field("pending", &pending)
            .finish()
    }
}

/// `Some(error)` where the future is ready with one, `None` where it is ready without one, and the
/// future back where it is not ready.
fn poll_once(mut future: PopFuture) -> Result<Option<wgpu::Error>, PopFuture> {
    let mut cx = Context::from_waker(Waker::noop());
    match future.as_mut().poll(&mut cx) {
        Poll::Ready(e) => Ok(e),
        Poll::Pending => Err(future),
    }
}

fn gpu_error(e: wgpu::Error) -> GpuError {
    match e {
        wgpu::Error::OutOfMemory { .. } => GpuError::OutOfMemory(e.to_string()),
        other => GpuError::Validation(other.to_string()),
    }
}

impl Deferred {
    /// The first error of the scopes kept from earlier calls that has arrived since (those that
    /// have arrived are dropped, error or not).
    pub(crate) fn check(&self) -> Result<(), GpuError> {
        let mut pending = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let mut first = None;
        for future in std::mem::take(&mut *pending) {
            match poll_once(future) {
                Ok(Some(e)) => first = first.or(Some(e)),
                Ok(None) => {}
                Err(future) => pending.push(future),
            }
        }
        first.map_or(Ok(()), |e| Err(gpu_error(e)))
    }

    /// Pops `guard`'s scope: its error if it has arrived, else kept for [`Deferred::check`].
    fn pop(&self, guard: wgpu::ErrorScopeGuard) -> Option<wgpu::Error> {
        match poll_once(Box::pin(guard.pop())) {
            Ok(e) => e,
            Err(future) => {
                self.0
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push(future);
                None
            }
        }
    }
}

/// Runs `f` inside validation and out-of-memory error scopes: first any error kept from an
/// earlier call, then `f`'s own where they have arrived, never blocking.
pub(crate) fn scoped<T>(
    device: &wgpu::Device,
    deferred: &Deferred,
    f: impl FnOnce() -> T,
) -> Result<T, GpuError> {
    deferred.check()?;
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    let v = deferred.pop(validation);
    let o = deferred.pop(oom);
    // Out of memory first: an allocation that failed makes the objects built on it invalid, and
    // the validation errors that follow are its consequence, not the cause.
    match o.or(v) {
        Some(e) => Err(gpu_error(e)),
        None => Ok(value),
    }
}
