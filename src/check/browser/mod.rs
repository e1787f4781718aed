//! The browser's side of a result: the translated WGSL drawn on the
//! browser's WebGPU (Tint and SwiftShader under Chromium) with the bytes
//! wgpu was given, and that frame judged by the CPU oracle built for the
//! browser's device ([`Profile::SWIFTSHADER`]: its rasterizer snaps
//! coarser than lavapipe's).

#[cfg(feature = "browser")]
mod frame;

use serde::Serialize;

use crate::compare::{ErrorStats, FrameDifference, PixelCounts, WorstPixel};

#[cfg(feature = "browser")]
pub(super) use frame::{draw, judge};

/// The browser's side of a result, where it drew.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BrowserSide {
    /// The browser and WebGPU adapter that drew.
    pub adapter: String,
    /// The device profile the CPU oracle took for this frame.
    pub profile: String,
    /// The browser's frame against the CPU oracle.
    pub pixels: PixelCounts,
    pub error: ErrorStats,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub worst: Vec<WorstPixel>,
    /// The browser's frame against wgpu's, pixel by pixel: information.
    pub versus_port: FrameDifference,
    /// The draw and readback in the page, milliseconds (building the
    /// pipeline included: the page keeps none).
    pub ms: f64,
}
