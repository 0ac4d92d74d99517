//! Crop and enlarge part of a PNG for close inspection:
//! `cargo run -p vinsect-plot --example crop -- IN.png OUT.png X Y W H SCALE`.

use std::fs::File;
use std::io::BufWriter;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let n = |i: usize| a[i].parse::<usize>();
    let (x0, y0, w, h, k) = (n(3)?, n(4)?, n(5)?, n(6)?, n(7)?);
    let mut dec = png::Decoder::new(File::open(&a[1])?);
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info()?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf)?;
    let ch = info.color_type.samples();
    let mut out = vec![0u8; w * k * h * k * 3];
    for y in 0..h * k {
        for x in 0..w * k {
            let (sx, sy) = (x0 + x / k, y0 + y / k);
            let si = (sy * info.width as usize + sx) * ch;
            let di = (y * w * k + x) * 3;
            out[di..di + 3].copy_from_slice(&buf[si..si + 3]);
        }
    }
    let mut enc = png::Encoder::new(
        BufWriter::new(File::create(&a[2])?),
        (w * k) as u32,
        (h * k) as u32,
    );
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(&out)?;
    Ok(())
}
