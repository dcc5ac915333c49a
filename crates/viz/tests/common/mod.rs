//! Helpers shared by the tests: decoding PNGs, counting coloured pixels,
//! fresh output directories.

#![allow(dead_code)]

use std::path::PathBuf;

/// A decoded RGB8 image.
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// RGB triples, row by row.
    pub pixels: Vec<[u8; 3]>,
}

/// Decode a PNG (RGB or RGBA, 8 bit) from bytes.
pub fn decode_png(bytes: &[u8]) -> Image {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("PNG size")];
    let info = reader.next_frame(&mut buf).expect("PNG frame");
    let channels = info.color_type.samples();
    assert!(
        channels == 3 || channels == 4,
        "unexpected PNG colour type {:?}",
        info.color_type
    );
    let pixels = buf[..info.buffer_size()]
        .chunks(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Image {
        width: info.width,
        height: info.height,
        pixels,
    }
}

impl Image {
    /// Pixels for which `pred` holds.
    pub fn count(&self, pred: impl Fn([u8; 3]) -> bool) -> usize {
        self.pixels.iter().filter(|p| pred(**p)).count()
    }

    /// Pixels in the rectangle `[x0, x1) x [y0, y1)` for which `pred` holds.
    pub fn count_in(
        &self,
        x0: u32,
        y0: u32,
        x1: u32,
        y1: u32,
        pred: impl Fn([u8; 3]) -> bool,
    ) -> usize {
        let mut n = 0;
        for y in y0..y1.min(self.height) {
            for x in x0..x1.min(self.width) {
                if pred(self.pixels[(y * self.width + x) as usize]) {
                    n += 1;
                }
            }
        }
        n
    }

    /// Number of distinct colours.
    pub fn distinct(&self) -> usize {
        let mut set = std::collections::HashSet::new();
        for p in &self.pixels {
            set.insert(*p);
        }
        set.len()
    }
}

/// Red-dominant pixels: the moving bodies (red to amber, shaded).
pub fn is_moving(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > 90 && r > g + 40 && r > b + 60
}

/// Green-dominant pixels: the static bodies (shaded).
pub fn is_static(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    g > 60 && g > r + 25 && g > b + 20
}

/// Not the white background.
pub fn is_ink(p: [u8; 3]) -> bool {
    p.iter().any(|&c| c < 235)
}

/// A fresh, empty directory for one test.
pub fn out_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("mott-viz-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("test output directory");
    dir
}
