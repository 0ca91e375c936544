//! Animated GIFs from RGB frames: each frame stores only the rectangle that changed since
//! the one before (a GIF keeps what it does not redraw), and an unchanged frame only
//! lengthens the previous one's delay.

use anyhow::{bail, Result};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// NeuQuant's sampling: 1 is slowest and best, 30 fastest; 10 is the gif crate's default.
const QUANT_SPEED: i32 = 10;

pub(super) struct Animation {
    encoder: gif::Encoder<BufWriter<File>>,
    width: u16,
    height: u16,
    /// The last frame's pixels, and it still to be written (its delay may grow).
    previous: Option<Vec<u8>>,
    pending: Option<gif::Frame<'static>>,
}

impl Animation {
    /// A looping animation of `width` x `height` pixels at `path`.
    pub fn create(path: &Path, width: u32, height: u32) -> Result<Animation> {
        let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
            bail!("{width} x {height} pixels is too large for a GIF");
        };
        let file = BufWriter::new(File::create(path)?);
        let mut encoder = gif::Encoder::new(file, w, h, &[])?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        Ok(Animation { encoder, width: w, height: h, previous: None, pending: None })
    }

    /// Adds a frame of RGB pixels (row by row), shown for `delay` hundredths of a second.
    pub fn add(&mut self, rgb: &[u8], delay: u16) -> Result<()> {
        let (w, h) = (usize::from(self.width), usize::from(self.height));
        if rgb.len() != w * h * 3 {
            bail!("a frame of {} bytes for {w} x {h} pixels", rgb.len());
        }
        let changed = match &self.previous {
            None => Some((0, 0, w, h)),
            Some(before) => changed_rect(before, rgb, w, h),
        };
        let Some((x0, y0, x1, y1)) = changed else {
            if let Some(frame) = &mut self.pending {
                frame.delay = frame.delay.saturating_add(delay);
            }
            return Ok(());
        };
        self.flush()?;
        let (cw, ch) = (x1 - x0, y1 - y0);
        let mut pixels = Vec::with_capacity(cw * ch * 3);
        for y in y0..y1 {
            pixels.extend_from_slice(&rgb[(y * w + x0) * 3..(y * w + x1) * 3]);
        }
        // The rectangle is within the u16 canvas, so these fit.
        let mut frame = gif::Frame::from_rgb_speed(cw as u16, ch as u16, &pixels, QUANT_SPEED);
        frame.left = x0 as u16;
        frame.top = y0 as u16;
        frame.delay = delay;
        frame.dispose = gif::DisposalMethod::Keep;
        self.pending = Some(frame);
        self.previous = Some(rgb.to_vec());
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if let Some(frame) = self.pending.take() {
            self.encoder.write_frame(&frame)?;
        }
        Ok(())
    }

    /// Writes the last frame and the file's end.
    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        let mut file = self.encoder.into_inner()?;
        std::io::Write::flush(&mut file)?;
        Ok(())
    }
}

/// The smallest rectangle `[x0, x1) x [y0, y1)` holding every pixel that differs, if any.
fn changed_rect(a: &[u8], b: &[u8], w: usize, h: usize) -> Option<(usize, usize, usize, usize)> {
    let row_differs = |y: usize| a[y * w * 3..(y + 1) * w * 3] != b[y * w * 3..(y + 1) * w * 3];
    let y0 = (0..h).find(|&y| row_differs(y))?;
    let y1 = (y0..h).rev().find(|&y| row_differs(y))? + 1;
    let column_differs =
        |x: usize| (y0..y1).any(|y| a[(y * w + x) * 3..(y * w + x) * 3 + 3] != b[(y * w + x) * 3..(y * w + x) * 3 + 3]);
    let x0 = (0..w).find(|&x| column_differs(x))?;
    let x1 = (x0..w).rev().find(|&x| column_differs(x))? + 1;
    Some((x0, y0, x1, y1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changed_rect_is_the_tight_box_of_the_differences() {
        let (w, h) = (7, 5);
        let a = vec![0u8; w * h * 3];
        assert_eq!(changed_rect(&a, &a, w, h), None);
        let mut b = a.clone();
        b[(w + 2) * 3 + 1] = 9; // (2, 1), green
        b[(3 * w + 5) * 3] = 9; // (5, 3), red
        assert_eq!(changed_rect(&a, &b, w, h), Some((2, 1, 6, 4)));
        let mut c = a.clone();
        c[(h * w - 1) * 3 + 2] = 1; // the last pixel, blue
        assert_eq!(changed_rect(&a, &c, w, h), Some((w - 1, h - 1, w, h)));
    }

    /// Frames decode back to what was added, each pixel near its colour (the palette is
    /// quantised), and an unchanged frame adds its delay to the one before.
    #[test]
    fn frames_decode_to_what_was_drawn() {
        let (w, h) = (16usize, 8usize);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.gif");
        let red = |x0: usize| -> Vec<u8> {
            let mut px = vec![255u8; w * h * 3];
            for y in 2..5 {
                for x in x0..x0 + 3 {
                    px[(y * w + x) * 3 + 1] = 0;
                    px[(y * w + x) * 3 + 2] = 0;
                }
            }
            px
        };
        let mut gif = Animation::create(&path, w as u32, h as u32).unwrap();
        gif.add(&red(1), 50).unwrap();
        gif.add(&red(1), 25).unwrap();
        gif.add(&red(9), 40).unwrap();
        assert!(gif.add(&[0u8; 3], 40).is_err());
        gif.finish().unwrap();

        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options.read_info(std::fs::File::open(&path).unwrap()).unwrap();
        let mut canvas = vec![0u8; w * h * 4];
        let mut delays = Vec::new();
        let mut last = Vec::new();
        while let Some(frame) = decoder.read_next_frame().unwrap() {
            delays.push(frame.delay);
            let (fl, ft, fw) = (usize::from(frame.left), usize::from(frame.top), usize::from(frame.width));
            for (k, px) in frame.buffer.chunks(4).enumerate() {
                let (x, y) = (fl + k % fw, ft + k / fw);
                canvas[(y * w + x) * 4..(y * w + x) * 4 + 4].copy_from_slice(px);
            }
            last = canvas.clone();
        }
        assert_eq!(delays, [75, 40]);
        let want = red(9);
        for k in 0..w * h {
            for c in 0..3 {
                assert!((i32::from(last[k * 4 + c]) - i32::from(want[k * 3 + c])).abs() <= 8, "pixel {k}");
            }
        }
    }
}
