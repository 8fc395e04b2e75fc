//! Structure as the eye sees it: the mean SSIM (Wang et al. 2004, as the
//! `image-compare` crate computes it: 8x8 windows) between the luminance of
//! source and texture, both blurred by the opponent eye's luminance σ at
//! `--view tv` and shown two pixels wide, for floyd-steinberg, atkinson,
//! nearest, plain dbs and the demo's wall setting (`--shimmer-weight 1`).
//! Higher keeps more of the picture's lines. Per picture, then the mean.
//!
//! `cargo run --release --example structure_trial -- assets/photos`
use crazy_tools::dither::dbs::{Search, search};
use crazy_tools::dither::{Method, Settings};
use crazy_tools::metrics::{Grid, blur};
use crazy_tools::view::View;

mod trial;

/// BT.601 luma of a 80x160 grid blurred by σ, shown 160x160.
fn seen(g: &Grid, sigma: f64) -> image::GrayImage {
    let b = blur(g, sigma);
    image::GrayImage::from_fn(160, 160, |x, y| {
        let c = b[y as usize * 80 + x as usize / 2];
        image::Luma([(0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2])
            .round()
            .clamp(0.0, 255.0) as u8])
    })
}

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "assets/photos".into());
    let names = trial::pictures(std::path::Path::new(&dir));
    let sigma = View::TV.opponent_sigmas()[0];
    let pens = Settings::default().pens;
    let labels = ["floyd-steinberg", "atkinson", "nearest", "dbs", "dbs W=1"];
    let mut sums = [0.0f64; 5];
    println!("{:24} {}", "picture", labels.join(" / "));
    for p in &names {
        let img = trial::read(p);
        let one = |method| trial::one_pass(&img, method, pens);
        let textures = [
            one(Method::FloydSteinberg),
            one(Method::Atkinson),
            one(Method::Nearest),
            search(&img, &pens, &Search::default()).0,
            search(
                &img,
                &pens,
                &Search {
                    shimmer_weight: 1.0,
                    ..Search::default()
                },
            )
            .0,
        ];
        let a = seen(&crazy_tools::metrics::grid_of_image(&img), sigma);
        let mut row = Vec::new();
        for (k, t) in textures.iter().enumerate() {
            let g: Grid = t
                .pens()
                .iter()
                .map(|&q| pens[q as usize].map(f64::from))
                .collect();
            let score = image_compare::gray_similarity_structure(
                &image_compare::Algorithm::MSSIMSimple,
                &a,
                &seen(&g, sigma),
            )
            .expect("same size")
            .score;
            sums[k] += score;
            row.push(format!("{score:.3}"));
        }
        println!(
            "{:24} {}",
            p.file_name().unwrap().to_string_lossy(),
            row.join(" / ")
        );
    }
    let n = names.len().max(1) as f64;
    let means: Vec<String> = sums.iter().map(|s| format!("{:.4}", s / n)).collect();
    println!("{:24} {}", "mean", means.join(" / "));
}
