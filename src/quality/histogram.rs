//! A PNG bar chart of the report's skewness histograms: for every measured cell type, the share of
//! its cells in each of the 10 skewness bins (shares, so that types of very different counts
//! compare), one colour per type.

use super::canvas::{blank, encode_png, text_available};
use crate::error::StageError;
use super::report::QualityReport;
use super::stats::{UnitDistribution, HISTOGRAM_BINS};
use plotters::prelude::*;

const TYPE_COLORS: [RGBColor; 4] =
    [RGBColor(49, 130, 189), RGBColor(230, 85, 13), RGBColor(49, 163, 84), RGBColor(117, 107, 177)];

/// PNG bytes of the skewness histogram.
pub fn skewness_histogram_png(report: &QualityReport, width: u32, height: u32) -> Result<Vec<u8>, StageError> {
    let (width, height) = (width.clamp(200, 4096), height.clamp(150, 4096));
    let types: Vec<(&String, &UnitDistribution)> =
        report.skewness.iter().filter(|(_, d)| d.count > 0).collect();
    if types.is_empty() {
        return Err(StageError::bad_input("no measured cells: nothing to draw a skewness histogram of"));
    }
    let shares: Vec<Vec<f64>> = types
        .iter()
        .map(|(_, d)| d.histogram.iter().map(|&n| 100.0 * n as f64 / d.count as f64).collect())
        .collect();
    let top = shares.iter().flatten().copied().fold(0.0, f64::max).max(1.0) * 1.08;
    let text = text_available();

    let mut buffer = blank(width, height);
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| StageError::failed(format!("drawing: {e}"));
        let mut builder = ChartBuilder::on(&root);
        builder.margin(12);
        if text {
            builder
                .caption("equiangle skewness", ("sans-serif", 20))
                .x_label_area_size(40)
                .y_label_area_size(56);
        }
        let mut chart = builder.build_cartesian_2d(0.0..1.0, 0.0..top).map_err(err)?;
        if text {
            chart
                .configure_mesh()
                .disable_x_mesh()
                .max_light_lines(0)
                .x_labels(11)
                .x_desc("skewness")
                .y_desc("% of cells of the type")
                .draw()
                .map_err(err)?;
        }
        let bin = 1.0 / HISTOGRAM_BINS as f64;
        let slot = bin / types.len() as f64;
        for (t, ((name, d), share)) in types.iter().zip(&shares).enumerate() {
            let color = TYPE_COLORS[t % TYPE_COLORS.len()];
            let bars = share.iter().enumerate().map(move |(k, &value)| {
                let x0 = k as f64 * bin + (t as f64 + 0.1) * slot;
                Rectangle::new([(x0, 0.0), (x0 + 0.8 * slot, value)], color.filled())
            });
            let series = chart.draw_series(bars).map_err(err)?;
            if text {
                series
                    .label(format!("{name}: {} cells, max {:.3}, p99 {:.3}", d.count, d.max, d.p99))
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], color.filled()));
            }
        }
        if text {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperMiddle)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    encode_png(&buffer, width, height)
}
