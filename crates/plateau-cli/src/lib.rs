//! Visual output of the `plateau` command-line tool, kept out of the `plateau` library so that it
//! stays free of image dependencies: a headless software renderer ([`render`]), convergence and
//! log–log plots ([`plot`]), and a self-contained HTML/WebGL viewer ([`viewer`]). Images are
//! [`canvas::Image`] buffers, encoded with [`canvas::Image::to_png`].
//!
//! ```
//! use plateau::geometry::DVec3;
//! use plateau_cli::render::{render, RenderOptions};
//!
//! let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
//! let img = render(&p, &[[0, 1, 2]], &RenderOptions { width: 64, height: 48, ..Default::default() })?;
//! assert_eq!((img.width, img.height), (64, 48));
//! let png: Vec<u8> = img.to_png()?;
//! # let _ = png;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod canvas;
pub mod colormap;
pub mod plot;
pub mod render;
pub mod text;
pub mod viewer;
