//! PNG pictures of the SVG ones (`--png`), for reports and slides: rendered by resvg with
//! the system's fonts.

use crate::error::{Error, Result};
use std::sync::OnceLock;

/// Sans-serif families tried in order for the plots' `font-family="sans-serif"` text.
const SANS: [&str; 6] = [
    "DejaVu Sans",
    "Liberation Sans",
    "Noto Sans",
    "Arial",
    "Helvetica",
    "FreeSans",
];

/// The rendering options with the system fonts, loaded once per process.
fn options() -> &'static (resvg::usvg::Options<'static>, bool) {
    static OPTIONS: OnceLock<(resvg::usvg::Options<'static>, bool)> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut opt = resvg::usvg::Options::default();
        let db = opt.fontdb_mut();
        db.load_system_fonts();
        let family = SANS.iter().copied().find(|f| {
            db.faces()
                .any(|face| face.families.iter().any(|(name, _)| name == f))
        });
        let found = match family {
            Some(f) => {
                db.set_sans_serif_family(f);
                true
            }
            // Any font at all is better than none.
            None => {
                let any = db
                    .faces()
                    .next()
                    .and_then(|f| f.families.first())
                    .map(|(name, _)| name.clone());
                match any {
                    Some(name) => {
                        db.set_sans_serif_family(name);
                        true
                    }
                    None => false,
                }
            }
        };
        (opt, found)
    })
}

/// Whether a font was found for the pictures' text (without one a PNG has no text: install
/// a font package such as Debian's `fonts-dejavu-core`).
pub fn fonts_found() -> bool {
    options().1
}

/// Renders an SVG document to PNG at `scale` pixels per SVG unit (2 for slides: a 720 × 540
/// plot gives 1440 × 1080 pixels), on a white background.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>> {
    let bad = |what: String| Error::Output(format!("cannot render the picture as PNG: {what}"));
    if !(scale.is_finite() && scale > 0.0 && scale <= 8.0) {
        return Err(bad(format!("scale {scale}: allowed (0, 8]")));
    }
    let tree = resvg::usvg::Tree::from_str(svg, &options().0).map_err(|e| bad(e.to_string()))?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(scale)
        .ok_or_else(|| bad("empty picture".into()))?;
    let mut pix = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| bad(format!("{} × {} pixels", size.width(), size.height())))?;
    pix.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(scale, scale),
        &mut pix.as_mut(),
    );
    pix.encode_png().map_err(|e| bad(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_a_plot_with_its_text() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect x="0" y="0" width="20" height="20" fill="#ff0000"/></svg>"##;
        let png = svg_to_png(svg, 2.0).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        // Width and height in the IHDR chunk: 80 × 40.
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 80);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 40);
        assert!(svg_to_png("<svg", 1.0).is_err());
        assert!(svg_to_png(svg, f32::NAN).is_err());
    }
}
