//! PNG plots of a systolic FSI run: pressures, volume and outflow, the
//! pressure-volume loop, and a bullseye map of the endocardial TAWSS.
//!
//! Plain data in (slices in the units their names state), PNG files out. The
//! text is set in DejaVu Sans, embedded in the binary
//! (`assets/fonts/DejaVuSans.ttf`), so the output depends on no font installed
//! on the system.
//!
//! Every plot is first drawn into an RGB buffer in memory, then encoded to
//! PNG. All input is checked before any file is touched.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Size of the time-series plots and of the PV loop [px].
pub const PLOT_SIZE_PX: (u32, u32) = (800, 600);
/// Size of the bullseye TAWSS map [px].
pub const BULLSEYE_SIZE_PX: (u32, u32) = (700, 600);

/// Time series of one systole, one entry per output sample.
#[derive(Debug, Clone, Copy)]
pub struct SystoleSeries<'a> {
    /// Sample times [s], strictly increasing.
    pub time_s: &'a [f64],
    /// Left-ventricular cavity pressure [mmHg].
    pub lv_pressure_mmhg: &'a [f64],
    /// Aortic pressure [mmHg].
    pub aortic_pressure_mmhg: &'a [f64],
    /// Left-ventricular cavity volume [mL].
    pub lv_volume_ml: &'a [f64],
    /// Flow through the aortic valve [mL/s], positive out of the ventricle.
    pub outflow_ml_s: &'a [f64],
    /// Whether the aortic valve is open at each sample.
    pub valve_open: &'a [bool],
}

/// Time-averaged wall shear stress on the endocardial surface, per vertex.
#[derive(Debug, Clone, Copy)]
pub struct EndocardialMap<'a> {
    /// Per surface vertex: circumferential angle [rad], any finite value
    /// (taken modulo 2 pi).
    pub angle_rad: &'a [f64],
    /// Per surface vertex: normalized depth in [0, 1] (0 = base rim, 1 = apex).
    pub depth: &'a [f64],
    /// Per surface vertex: time-averaged wall shear stress [Pa], >= 0.
    pub tawss_pa: &'a [f64],
    /// Low-TAWSS threshold [Pa], >= 0, marked on the colour bar.
    pub threshold_pa: f64,
}

/// What can go wrong while plotting. Bad input is reported, naming the field
/// (and the index), before any file is written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A series holds no sample.
    #[error("plot input `{field}` is empty; at least one sample is needed")]
    Empty {
        /// The empty field.
        field: &'static str,
    },
    /// A series has a different length than the series it belongs with.
    #[error(
        "plot input `{field}` has {len} entries but `{reference}` has {expected}; \
         they must have the same length"
    )]
    LengthMismatch {
        /// The field of the wrong length.
        field: &'static str,
        /// Its length.
        len: usize,
        /// The field whose length it must match.
        reference: &'static str,
        /// That length.
        expected: usize,
    },
    /// A value is NaN or infinite.
    #[error("plot input `{field}[{index}]` = {value} is not finite")]
    NonFinite {
        /// The field.
        field: &'static str,
        /// Index of the value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A value lies outside its allowed range.
    #[error("plot input `{field}[{index}]` = {value} is outside the allowed range {allowed}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// Index of the value.
        index: usize,
        /// The value.
        value: f64,
        /// The allowed range, e.g. `[0, 1]`.
        allowed: &'static str,
    },
    /// Sample times do not increase.
    #[error(
        "plot input `time_s[{index}]` = {value} s is not after `time_s[{previous_index}]` = \
         {previous} s; sample times must increase strictly"
    )]
    TimeNotIncreasing {
        /// Index of the offending sample (>= 1).
        index: usize,
        /// Its time [s].
        value: f64,
        /// Index of the sample before, `index - 1`.
        previous_index: usize,
        /// Time of the sample before [s].
        previous: f64,
    },
    /// The low-TAWSS threshold is not a finite value >= 0.
    #[error("plot input `threshold_pa` = {value} is outside the allowed range [0, inf) (finite)")]
    Threshold {
        /// The value.
        value: f64,
    },
    /// The output directory could not be created.
    #[error("{dir}: cannot create the plot directory: {source}")]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// Drawing or encoding a plot failed.
    #[error("{file}: cannot draw the plot: {cause}")]
    Draw {
        /// The plot file.
        file: PathBuf,
        /// What plotters or the PNG encoder reported.
        cause: String,
    },
    /// The embedded font could not be registered with plotters.
    #[error("the embedded font assets/fonts/DejaVuSans.ttf could not be parsed")]
    Font,
}

/// Writes the plots of one systole into `dir` (created if missing):
/// `pressures.png`, `volume.png`, `pv_loop.png` and, if `map` is given,
/// `tawss_bullseye.png`. Returns the paths written, in that order.
///
/// All input is validated first; on bad input no file is written.
pub fn write_systole_plots(
    dir: &Path,
    case_name: &str,
    series: &SystoleSeries,
    map: Option<&EndocardialMap>,
) -> Result<Vec<PathBuf>, PlotError> {
    validate_series(series)?;
    if let Some(m) = map {
        validate_map(m)?;
    }
    register_font()?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;

    let mut plots = vec![
        Plot::Pressures(series),
        Plot::Volume(series),
        Plot::PvLoop(series),
    ];
    plots.extend(map.map(Plot::Bullseye));

    let mut written = Vec::with_capacity(plots.len());
    for plot in plots {
        let file = dir.join(plot.file_name());
        let rgb = plot
            .render_rgb(case_name)
            .map_err(|e| draw_error(&file, e))?;
        write_png(&file, plot.size_px(), &rgb)?;
        written.push(file);
    }
    Ok(written)
}

/// One of the plots, with the data it shows.
#[derive(Clone, Copy)]
enum Plot<'s, 'a> {
    Pressures(&'s SystoleSeries<'a>),
    Volume(&'s SystoleSeries<'a>),
    PvLoop(&'s SystoleSeries<'a>),
    Bullseye(&'s EndocardialMap<'a>),
}

impl Plot<'_, '_> {
    fn file_name(&self) -> &'static str {
        match self {
            Plot::Pressures(_) => "pressures.png",
            Plot::Volume(_) => "volume.png",
            Plot::PvLoop(_) => "pv_loop.png",
            Plot::Bullseye(_) => "tawss_bullseye.png",
        }
    }

    fn size_px(&self) -> (u32, u32) {
        match self {
            Plot::Bullseye(_) => BULLSEYE_SIZE_PX,
            _ => PLOT_SIZE_PX,
        }
    }

    /// Draws the plot into a white RGB buffer (3 bytes per pixel, rows top to
    /// bottom) of `size_px()` pixels. The input must have been validated.
    fn render_rgb(&self, case_name: &str) -> Result<Vec<u8>, AreaError> {
        let size = self.size_px();
        let mut rgb = vec![255u8; 3 * size.0 as usize * size.1 as usize];
        {
            let area = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
            area.fill(&WHITE)?;
            match *self {
                Plot::Pressures(s) => draw_pressures(&area, case_name, s)?,
                Plot::Volume(s) => draw_volume(&area, case_name, s)?,
                Plot::PvLoop(s) => draw_pv_loop(&area, case_name, s)?,
                Plot::Bullseye(m) => draw_bullseye(&area, case_name, m)?,
            }
            area.present()?;
        }
        Ok(rgb)
    }
}

// ---------------------------------------------------------------------------
// Input checks

fn validate_series(s: &SystoleSeries) -> Result<(), PlotError> {
    let n = s.time_s.len();
    if n == 0 {
        return Err(PlotError::Empty { field: "time_s" });
    }
    for (field, len) in [
        ("lv_pressure_mmhg", s.lv_pressure_mmhg.len()),
        ("aortic_pressure_mmhg", s.aortic_pressure_mmhg.len()),
        ("lv_volume_ml", s.lv_volume_ml.len()),
        ("outflow_ml_s", s.outflow_ml_s.len()),
        ("valve_open", s.valve_open.len()),
    ] {
        check_len(field, len, "time_s", n)?;
    }
    for (field, values) in [
        ("time_s", s.time_s),
        ("lv_pressure_mmhg", s.lv_pressure_mmhg),
        ("aortic_pressure_mmhg", s.aortic_pressure_mmhg),
        ("lv_volume_ml", s.lv_volume_ml),
        ("outflow_ml_s", s.outflow_ml_s),
    ] {
        check_finite(field, values)?;
    }
    for (index, w) in s.time_s.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err(PlotError::TimeNotIncreasing {
                index: index + 1,
                value: w[1],
                previous_index: index,
                previous: w[0],
            });
        }
    }
    Ok(())
}

fn validate_map(m: &EndocardialMap) -> Result<(), PlotError> {
    let n = m.angle_rad.len();
    if n == 0 {
        return Err(PlotError::Empty { field: "angle_rad" });
    }
    check_len("depth", m.depth.len(), "angle_rad", n)?;
    check_len("tawss_pa", m.tawss_pa.len(), "angle_rad", n)?;
    check_finite("angle_rad", m.angle_rad)?;
    check_finite("depth", m.depth)?;
    check_finite("tawss_pa", m.tawss_pa)?;
    check_range("depth", m.depth, |d| (0.0..=1.0).contains(&d), "[0, 1]")?;
    check_range("tawss_pa", m.tawss_pa, |t| t >= 0.0, "[0, inf)")?;
    if !(m.threshold_pa.is_finite() && m.threshold_pa >= 0.0) {
        return Err(PlotError::Threshold {
            value: m.threshold_pa,
        });
    }
    Ok(())
}

fn check_len(
    field: &'static str,
    len: usize,
    reference: &'static str,
    expected: usize,
) -> Result<(), PlotError> {
    if len == expected {
        Ok(())
    } else {
        Err(PlotError::LengthMismatch {
            field,
            len,
            reference,
            expected,
        })
    }
}

fn check_finite(field: &'static str, values: &[f64]) -> Result<(), PlotError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(PlotError::NonFinite {
            field,
            index,
            value: values[index],
        }),
    }
}

fn check_range(
    field: &'static str,
    values: &[f64],
    allowed: impl Fn(f64) -> bool,
    allowed_text: &'static str,
) -> Result<(), PlotError> {
    match values.iter().position(|&v| !allowed(v)) {
        None => Ok(()),
        Some(index) => Err(PlotError::OutOfRange {
            field,
            index,
            value: values[index],
            allowed: allowed_text,
        }),
    }
}

// ---------------------------------------------------------------------------
// Rendering

type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;
type AreaError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// Font family every text of the plots uses; it is also plotters' default
/// for axis labels and legends.
const FONT: &str = "sans-serif";
const DEJAVU_SANS_TTF: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS_TTF).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

fn draw_error(file: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw {
        file: file.to_path_buf(),
        cause: e.to_string(),
    }
}

/// Encodes an RGB buffer of `size` pixels as a PNG file.
fn write_png(file: &Path, size: (u32, u32), rgb: &[u8]) -> Result<(), PlotError> {
    let mut backend = BitMapBackend::new(file, size);
    backend
        .blit_bitmap((0, 0), size, rgb)
        .and_then(|()| backend.present())
        .map_err(|e| draw_error(file, e))
}

/// `lo..hi` padded by 5 % of the span on each side; a constant series gets a
/// span of 10 % of its magnitude (at least 1).
fn padded_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let span = hi - lo;
    if span > 0.0 {
        (lo - 0.05 * span)..(hi + 0.05 * span)
    } else {
        let half = (0.05 * lo.abs()).max(0.5);
        (lo - half)..(hi + half)
    }
}

/// Runs of consecutive samples with the valve open, as inclusive index pairs.
fn valve_open_runs(open: &[bool]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, &o) in open.iter().enumerate() {
        match (o, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, open.len() - 1));
    }
    runs
}

/// Time intervals [ms] during which the valve is open: each sample stands for
/// the interval between the midpoints to its neighbours.
fn valve_open_intervals_ms(time_s: &[f64], open: &[bool]) -> Vec<(f64, f64)> {
    let last = time_s.len() - 1;
    valve_open_runs(open)
        .into_iter()
        .map(|(i, j)| {
            let a = if i == 0 {
                time_s[0]
            } else {
                0.5 * (time_s[i - 1] + time_s[i])
            };
            let b = if j == last {
                time_s[last]
            } else {
                0.5 * (time_s[j] + time_s[j + 1])
            };
            (1e3 * a, 1e3 * b)
        })
        .collect()
}

const LVP_COLOUR: RGBColor = RGBColor(200, 30, 30);
const AOP_COLOUR: RGBColor = RGBColor(30, 70, 200);
const VOLUME_COLOUR: RGBColor = RGBColor(20, 120, 60);
const OUTFLOW_COLOUR: RGBColor = RGBColor(150, 60, 170);
const VALVE_SHADE: RGBColor = RGBColor(255, 215, 140);
const THRESHOLD_COLOUR: RGBColor = RGBColor(230, 20, 20);

fn time_range_ms(time_s: &[f64]) -> Range<f64> {
    let (t0, t1) = (1e3 * time_s[0], 1e3 * time_s[time_s.len() - 1]);
    if t1 > t0 {
        t0..t1
    } else {
        padded_range([t0].into_iter())
    }
}

/// Shades the valve-open intervals over the full height `y` of a chart.
fn shade_valve_open<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    s: &SystoleSeries,
    y: &Range<f64>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let intervals = valve_open_intervals_ms(s.time_s, s.valve_open);
    if intervals.is_empty() {
        return Ok(());
    }
    let (y0, y1) = (y.start, y.end);
    chart
        .draw_series(
            intervals
                .into_iter()
                .map(|(a, b)| Rectangle::new([(a, y0), (b, y1)], VALVE_SHADE.filled())),
        )?
        .label("aortic valve open")
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], VALVE_SHADE.filled()));
    Ok(())
}

fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// LV and aortic pressure [mmHg] against time [ms], valve-open time shaded.
fn draw_pressures(area: &Area, case_name: &str, s: &SystoleSeries) -> Result<(), AreaError> {
    let t = time_range_ms(s.time_s);
    let p = padded_range(
        s.lv_pressure_mmhg
            .iter()
            .chain(s.aortic_pressure_mmhg)
            .copied(),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{case_name}: LV and aortic pressure"), (FONT, 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(t.clone(), p.clone())?;
    chart
        .configure_mesh()
        .x_desc("time [ms]")
        .y_desc("pressure [mmHg]")
        .label_style((FONT, 15))
        .draw()?;
    shade_valve_open(&mut chart, s, &p)?;
    for (values, colour, label) in [
        (s.lv_pressure_mmhg, LVP_COLOUR, "LV pressure"),
        (s.aortic_pressure_mmhg, AOP_COLOUR, "aortic pressure"),
    ] {
        let style = colour.stroke_width(2);
        chart
            .draw_series(LineSeries::new(
                s.time_s.iter().zip(values).map(|(&t, &v)| (1e3 * t, v)),
                style,
            ))?
            .label(label)
            .legend(legend_line(style));
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// LV volume [mL] against time [ms] (left axis), aortic outflow [mL/s] on the
/// right axis, valve-open time shaded.
fn draw_volume(area: &Area, case_name: &str, s: &SystoleSeries) -> Result<(), AreaError> {
    let t = time_range_ms(s.time_s);
    let v = padded_range(s.lv_volume_ml.iter().copied());
    let q = padded_range(s.outflow_ml_s.iter().copied());
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{case_name}: LV volume and outflow"), (FONT, 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .right_y_label_area_size(70)
        .build_cartesian_2d(t.clone(), v.clone())?
        .set_secondary_coord(t, q);
    chart
        .configure_mesh()
        .x_desc("time [ms]")
        .y_desc("LV volume [mL]")
        .label_style((FONT, 15))
        .draw()?;
    chart
        .configure_secondary_axes()
        .y_desc("aortic outflow [mL/s]")
        .label_style((FONT, 15))
        .draw()?;
    shade_valve_open(&mut chart, s, &v)?;
    let volume_style = VOLUME_COLOUR.stroke_width(2);
    chart
        .draw_series(LineSeries::new(
            s.time_s
                .iter()
                .zip(s.lv_volume_ml)
                .map(|(&t, &v)| (1e3 * t, v)),
            volume_style,
        ))?
        .label("LV volume (left axis)")
        .legend(legend_line(volume_style));
    let outflow_style = OUTFLOW_COLOUR.stroke_width(1);
    chart
        .draw_secondary_series(LineSeries::new(
            s.time_s
                .iter()
                .zip(s.outflow_ml_s)
                .map(|(&t, &q)| (1e3 * t, q)),
            outflow_style,
        ))?
        .label("aortic outflow (right axis)")
        .legend(legend_line(outflow_style));
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// LV pressure [mmHg] against LV volume [mL]; the valve-open (ejection)
/// samples are drawn thicker, the first sample is marked.
fn draw_pv_loop(area: &Area, case_name: &str, s: &SystoleSeries) -> Result<(), AreaError> {
    let v = padded_range(s.lv_volume_ml.iter().copied());
    let p = padded_range(s.lv_pressure_mmhg.iter().copied());
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{case_name}: pressure-volume loop"), (FONT, 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(v, p)?;
    chart
        .configure_mesh()
        .x_desc("LV volume [mL]")
        .y_desc("LV pressure [mmHg]")
        .label_style((FONT, 15))
        .draw()?;
    let point = |k: usize| (s.lv_volume_ml[k], s.lv_pressure_mmhg[k]);
    let loop_style = AOP_COLOUR.stroke_width(2);
    chart
        .draw_series(LineSeries::new((0..s.time_s.len()).map(point), loop_style))?
        .label("LV pressure-volume")
        .legend(legend_line(loop_style));
    let runs = valve_open_runs(s.valve_open);
    if !runs.is_empty() {
        let open_style = LVP_COLOUR.stroke_width(4);
        chart
            .draw_series(runs.into_iter().map(|(i, j)| {
                PathElement::new((i..=j).map(point).collect::<Vec<_>>(), open_style)
            }))?
            .label("aortic valve open")
            .legend(legend_line(open_style));
    }
    chart
        .draw_series(std::iter::once(Circle::new(point(0), 5, BLACK.filled())))?
        .label(format!("start, t = {:.1} ms", 1e3 * s.time_s[0]))
        .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

// ---------------------------------------------------------------------------
// Bullseye

/// Where the bullseye disk sits in the image: pixel `centre_px` holds the apex
/// (depth 1), the circle of radius `radius_px` around that pixel's centre is
/// the base rim (depth 0).
#[derive(Debug, Clone, Copy)]
struct BullseyeLayout {
    centre_px: (i32, i32),
    radius_px: f64,
}

const BULLSEYE: BullseyeLayout = BullseyeLayout {
    centre_px: (270, 315),
    radius_px: 230.0,
};

/// Colour-bar strip of the bullseye image: top-left corner and size [px].
const COLOUR_BAR_AREA: ((i32, i32), (u32, u32)) = ((535, 70), (165, 500));

/// Bullseye position of a surface point: radius r = 1 - depth, polar angle =
/// circumferential angle, counter-clockwise from the +x (right) direction, so
/// angle pi/2 points up in the image.
fn bullseye_point(angle_rad: f64, depth: f64) -> [f64; 2] {
    let r = 1.0 - depth;
    [r * angle_rad.cos(), r * angle_rad.sin()]
}

/// Viridis (matplotlib's default colour map), sampled at 8 evenly spaced
/// points, interpolated linearly in RGB.
const VIRIDIS: [(u8, u8, u8); 8] = [
    (68, 1, 84),
    (70, 50, 127),
    (54, 92, 141),
    (39, 127, 143),
    (31, 162, 136),
    (74, 194, 110),
    (160, 219, 57),
    (254, 232, 37),
];

/// Colour of the normalized value `t` (clamped to [0, 1]): 0 = low end,
/// 1 = high end.
fn colour_map(t: f64) -> RGBColor {
    let x = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// TAWSS range [Pa] of the colour scale: the data's range, widened to hold
/// the threshold; a constant field gets a span of 10 % of its value (at
/// least 1e-3 Pa).
fn tawss_scale_pa(m: &EndocardialMap) -> (f64, f64) {
    let (lo, hi) = m
        .tawss_pa
        .iter()
        .fold((m.threshold_pa, m.threshold_pa), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + (0.1 * lo).max(1e-3))
    }
}

/// Number of nearest vertices blended per pixel.
const IDW_NEIGHBOURS: usize = 8;

/// Scattered vertex values on the bullseye disk, binned on a uniform grid
/// over [-1, 1]^2 for nearest-neighbour queries.
///
/// The distance between two surface points is the chord between their
/// bullseye positions, |p - q|^2 = r_p^2 + r_q^2 - 2 r_p r_q cos(theta_p -
/// theta_q) with r = 1 - depth: a metric on (angle, depth) that is periodic in
/// the angle (no seam at 2 pi) and shrinks angular gaps towards the apex,
/// where all angles meet.
struct BullseyeSampler {
    points: Vec<[f64; 2]>,
    values: Vec<f64>,
    cells_per_side: usize,
    cell_size: f64,
    /// CSR: vertices of cell c are `cell_items[cell_start[c]..cell_start[c + 1]]`.
    cell_start: Vec<usize>,
    cell_items: Vec<usize>,
}

impl BullseyeSampler {
    fn new(m: &EndocardialMap) -> Self {
        let points: Vec<[f64; 2]> = m
            .angle_rad
            .iter()
            .zip(m.depth)
            .map(|(&a, &d)| bullseye_point(a, d))
            .collect();
        // About two vertices per cell on average.
        let cells_per_side = ((points.len() as f64 / 2.0).sqrt().ceil() as usize).clamp(1, 512);
        let cell_size = 2.0 / cells_per_side as f64;
        let mut sampler = Self {
            points,
            values: m.tawss_pa.to_vec(),
            cells_per_side,
            cell_size,
            cell_start: vec![0; cells_per_side * cells_per_side + 1],
            cell_items: Vec::new(),
        };
        let cells: Vec<usize> = sampler
            .points
            .iter()
            .map(|&p| {
                let (i, j) = sampler.cell_of(p);
                j * cells_per_side + i
            })
            .collect();
        for &c in &cells {
            sampler.cell_start[c + 1] += 1;
        }
        for c in 0..cells_per_side * cells_per_side {
            sampler.cell_start[c + 1] += sampler.cell_start[c];
        }
        let mut fill = sampler.cell_start.clone();
        sampler.cell_items = vec![0; cells.len()];
        for (vertex, &c) in cells.iter().enumerate() {
            sampler.cell_items[fill[c]] = vertex;
            fill[c] += 1;
        }
        sampler
    }

    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        let n = self.cells_per_side;
        let index = |x: f64| (((x + 1.0) / self.cell_size).floor().max(0.0) as usize).min(n - 1);
        (index(p[0]), index(p[1]))
    }

    /// Inverse-distance-weighted value at bullseye position `p` from the
    /// `IDW_NEIGHBOURS` nearest vertices: v = sum(v_k / d_k^2) / sum(1 / d_k^2),
    /// or the vertex's own value where `p` hits one.
    fn value_at(&self, p: [f64; 2]) -> f64 {
        // (squared distance, vertex), sorted ascending; unused slots hold inf.
        let mut nearest = [(f64::INFINITY, usize::MAX); IDW_NEIGHBOURS];
        let k = IDW_NEIGHBOURS.min(self.points.len());
        let n = self.cells_per_side as isize;
        let (ci, cj) = self.cell_of(p);
        let (ci, cj) = (ci as isize, cj as isize);
        let mut ring = 0isize;
        loop {
            for j in (cj - ring).max(0)..=(cj + ring).min(n - 1) {
                for i in (ci - ring).max(0)..=(ci + ring).min(n - 1) {
                    if (i - ci).abs() != ring && (j - cj).abs() != ring {
                        continue; // inside the ring, already visited
                    }
                    let c = j as usize * self.cells_per_side + i as usize;
                    for &vertex in &self.cell_items[self.cell_start[c]..self.cell_start[c + 1]] {
                        let q = self.points[vertex];
                        let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                        insert_nearest(&mut nearest, (d2, vertex));
                    }
                }
            }
            // Unvisited vertices lie outside the block of cells within `ring`
            // of (ci, cj), at least `reach` away from p.
            let block_lo = |c: isize| -1.0 + (c - ring) as f64 * self.cell_size;
            let block_hi = |c: isize| -1.0 + (c + ring + 1) as f64 * self.cell_size;
            let mut reach = f64::INFINITY;
            if ci - ring > 0 {
                reach = reach.min(p[0] - block_lo(ci));
            }
            if ci + ring < n - 1 {
                reach = reach.min(block_hi(ci) - p[0]);
            }
            if cj - ring > 0 {
                reach = reach.min(p[1] - block_lo(cj));
            }
            if cj + ring < n - 1 {
                reach = reach.min(block_hi(cj) - p[1]);
            }
            let kth = nearest[k - 1].0;
            if reach.is_infinite() || (kth.is_finite() && kth <= reach.max(0.0).powi(2)) {
                break;
            }
            ring += 1;
        }
        if nearest[0].0 == 0.0 {
            return self.values[nearest[0].1];
        }
        let (mut weighted, mut weights) = (0.0, 0.0);
        for &(d2, vertex) in &nearest[..k] {
            weighted += self.values[vertex] / d2;
            weights += 1.0 / d2;
        }
        weighted / weights
    }
}

/// Inserts `candidate` into the ascending list `nearest`, dropping the last.
fn insert_nearest(nearest: &mut [(f64, usize); IDW_NEIGHBOURS], candidate: (f64, usize)) {
    if candidate.0 >= nearest[IDW_NEIGHBOURS - 1].0 {
        return;
    }
    let mut k = IDW_NEIGHBOURS - 1;
    while k > 0 && nearest[k - 1].0 > candidate.0 {
        nearest[k] = nearest[k - 1];
        k -= 1;
    }
    nearest[k] = candidate;
}

/// Polar map of the endocardial TAWSS: apex at the centre, base rim at the
/// edge (r = 1 - depth), circumferential angle counter-clockwise from the
/// right; each pixel of the disk takes the inverse-distance-weighted value of
/// the nearest vertices. A colour bar in Pa carries the threshold as a red
/// line.
fn draw_bullseye(area: &Area, case_name: &str, m: &EndocardialMap) -> Result<(), AreaError> {
    let (lo, hi) = tawss_scale_pa(m);
    let sampler = BullseyeSampler::new(m);
    let BullseyeLayout {
        centre_px: (cx, cy),
        radius_px,
    } = BULLSEYE;
    let reach = radius_px.ceil() as i32 + 1;
    for py in cy - reach..=cy + reach {
        for px in cx - reach..=cx + reach {
            let p = [(px - cx) as f64 / radius_px, (cy - py) as f64 / radius_px];
            if p[0] * p[0] + p[1] * p[1] > 1.0 {
                continue;
            }
            let tawss = sampler.value_at(p);
            area.draw_pixel((px, py), &colour_map((tawss - lo) / (hi - lo)))?;
        }
    }
    area.draw(&Circle::new((cx, cy), radius_px.round() as i32, BLACK))?;

    let centred = |size: u32| {
        TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
    };
    area.draw_text(
        &format!("{case_name}: endocardial TAWSS"),
        &centred(24),
        (BULLSEYE_SIZE_PX.0 as i32 / 2, 25),
    )?;
    let label_r = radius_px + 16.0;
    for (deg, text) in [(0.0, "0°"), (90.0, "90°"), (180.0, "180°"), (270.0, "270°")] {
        let a = f64::to_radians(deg);
        let pos = (
            cx + (label_r * a.cos()).round() as i32,
            cy - (label_r * a.sin()).round() as i32,
        );
        area.draw_text(text, &centred(15), pos)?;
    }
    area.draw_text(
        "centre = apex, rim = base; angle counter-clockwise",
        &centred(15),
        (cx, BULLSEYE_SIZE_PX.1 as i32 - 14),
    )?;

    let ((bx, by), (bw, bh)) = COLOUR_BAR_AREA;
    let bar_area = area.clone().shrink((bx, by), (bw, bh));
    let mut bar = ChartBuilder::on(&bar_area)
        .margin_top(8)
        .margin_bottom(8)
        .margin_right(62)
        .y_label_area_size(63)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc("TAWSS [Pa]")
        .label_style((FONT, 14))
        .draw()?;
    const STEPS: usize = 256;
    let dv = (hi - lo) / STEPS as f64;
    bar.draw_series((0..STEPS).map(|k| {
        let v = lo + k as f64 * dv;
        Rectangle::new(
            [(0.0, v), (1.0, v + dv)],
            colour_map((k as f64 + 0.5) / STEPS as f64).filled(),
        )
    }))?;
    bar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.stroke_width(1),
    )))?;
    let thr = m.threshold_pa;
    bar.draw_series(std::iter::once(PathElement::new(
        vec![(-0.15, thr), (1.15, thr)],
        THRESHOLD_COLOUR.stroke_width(3),
    )))?;
    let (tx, ty) = bar.backend_coord(&(1.0, thr));
    let thr_style = TextStyle::from((FONT, 13).into_font())
        .color(&THRESHOLD_COLOUR)
        .pos(Pos::new(HPos::Left, VPos::Center));
    area.draw_text("threshold", &thr_style, (tx + 8, ty - 8))?;
    area.draw_text(
        &format!("{} Pa", three_significant(thr)),
        &thr_style,
        (tx + 8, ty + 8),
    )?;
    Ok(())
}

/// `v` with three significant digits (no exponent), e.g. 0.400, 12.5, 0.00250.
fn three_significant(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One systole sampled every millisecond: valve open from 60 to 250 ms,
    /// LVP and AoP in mmHg, volume ejected while the valve is open.
    struct Systole {
        time_s: Vec<f64>,
        lvp: Vec<f64>,
        aop: Vec<f64>,
        volume: Vec<f64>,
        outflow: Vec<f64>,
        open: Vec<bool>,
    }

    fn systole() -> Systole {
        let time_s: Vec<f64> = (0..=300).map(|k| k as f64 * 1e-3).collect();
        let open: Vec<bool> = time_s.iter().map(|&t| (0.06..0.25).contains(&t)).collect();
        let shape = |t: f64| (std::f64::consts::PI * t / 0.3).sin().powi(2);
        let lvp = time_s.iter().map(|&t| 8.0 + 112.0 * shape(t)).collect();
        let aop = time_s.iter().map(|&t| 80.0 + 40.0 * shape(t)).collect();
        let outflow: Vec<f64> = time_s
            .iter()
            .zip(&open)
            .map(|(&t, &o)| if o { 400.0 * shape(t) } else { 0.0 })
            .collect();
        let mut volume = vec![120.0];
        for q in &outflow[1..] {
            volume.push(volume.last().unwrap() - q * 1e-3);
        }
        Systole {
            time_s,
            lvp,
            aop,
            volume,
            outflow,
            open,
        }
    }

    impl Systole {
        fn series(&self) -> SystoleSeries<'_> {
            SystoleSeries {
                time_s: &self.time_s,
                lv_pressure_mmhg: &self.lvp,
                aortic_pressure_mmhg: &self.aop,
                lv_volume_ml: &self.volume,
                outflow_ml_s: &self.outflow,
                valve_open: &self.open,
            }
        }
    }

    /// Vertices on 24 rings from the base rim (depth 0) towards the apex, 48
    /// per ring, plus one apex vertex (depth 1); TAWSS = `field(angle, depth)`.
    struct Surface {
        angle_rad: Vec<f64>,
        depth: Vec<f64>,
        tawss_pa: Vec<f64>,
    }

    fn surface(field: impl Fn(f64, f64) -> f64) -> Surface {
        let (rings, per_ring) = (24, 48);
        let mut s = Surface {
            angle_rad: Vec::new(),
            depth: Vec::new(),
            tawss_pa: Vec::new(),
        };
        for j in 0..rings {
            let depth = j as f64 / rings as f64;
            for i in 0..per_ring {
                let angle = std::f64::consts::TAU * i as f64 / per_ring as f64;
                s.angle_rad.push(angle);
                s.depth.push(depth);
                s.tawss_pa.push(field(angle, depth));
            }
        }
        s.angle_rad.push(0.0);
        s.depth.push(1.0);
        s.tawss_pa.push(field(0.0, 1.0));
        s
    }

    impl Surface {
        fn map(&self, threshold_pa: f64) -> EndocardialMap<'_> {
            EndocardialMap {
                angle_rad: &self.angle_rad,
                depth: &self.depth,
                tawss_pa: &self.tawss_pa,
                threshold_pa,
            }
        }
    }

    /// 0.05 Pa towards the apex (depth > 0.6), 2 Pa towards the base
    /// (depth < 0.4), linear in between.
    fn apex_low_base_high(_angle: f64, depth: f64) -> f64 {
        let s = ((depth - 0.4) / 0.2).clamp(0.0, 1.0);
        2.0 + s * (0.05 - 2.0)
    }

    fn pixel(rgb: &[u8], width: u32, (x, y): (i32, i32)) -> RGBColor {
        let k = 3 * (y as usize * width as usize + x as usize);
        RGBColor(rgb[k], rgb[k + 1], rgb[k + 2])
    }

    /// Pixel of the bullseye at polar position (r, angle), r in units of the
    /// disk radius.
    fn bullseye_pixel(r: f64, angle_rad: f64) -> (i32, i32) {
        let (cx, cy) = BULLSEYE.centre_px;
        let rad = r * BULLSEYE.radius_px;
        (
            cx + (rad * angle_rad.cos()).round() as i32,
            cy - (rad * angle_rad.sin()).round() as i32,
        )
    }

    fn render_bullseye(map: &EndocardialMap) -> Vec<u8> {
        validate_map(map).unwrap();
        register_font().unwrap();
        Plot::Bullseye(map).render_rgb("test").unwrap()
    }

    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= b as u32;
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    /// Checks the PNG structure (signature, every chunk's length and CRC, IHDR
    /// first, IDAT present, IEND last) and returns IHDR's (width, height,
    /// bit depth, colour type).
    fn png_header(bytes: &[u8]) -> (u32, u32, u8, u8) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        let be32 = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        let mut at = 8;
        let mut kinds = Vec::new();
        let mut header = None;
        while at < bytes.len() {
            assert!(at + 12 <= bytes.len(), "truncated chunk at byte {at}");
            let len = be32(&bytes[at..]) as usize;
            let kind = &bytes[at + 4..at + 8];
            let end = at + 8 + len;
            assert!(
                end + 4 <= bytes.len(),
                "chunk at byte {at} runs past the end"
            );
            assert_eq!(
                be32(&bytes[end..]),
                crc32(&bytes[at + 4..end]),
                "CRC of chunk {}",
                String::from_utf8_lossy(kind)
            );
            if kind == b"IHDR" {
                let d = &bytes[at + 8..end];
                assert_eq!(len, 13, "IHDR length");
                header = Some((be32(d), be32(&d[4..]), d[8], d[9]));
            }
            kinds.push(kind.to_vec());
            at = end + 4;
        }
        assert_eq!(kinds.first().map(Vec::as_slice), Some(&b"IHDR"[..]));
        assert_eq!(kinds.last().map(Vec::as_slice), Some(&b"IEND"[..]));
        assert!(kinds.iter().any(|k| k == b"IDAT"), "no IDAT chunk");
        header.unwrap()
    }

    #[test]
    fn plot_writes_valid_pngs() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("plots");
        let sys = systole();
        let surf = surface(apex_low_base_high);
        let written =
            write_systole_plots(&out, "synthetic", &sys.series(), Some(&surf.map(0.4))).unwrap();
        let names: Vec<_> = written
            .iter()
            .map(|p| p.file_name().unwrap().to_str().unwrap())
            .collect();
        assert_eq!(
            names,
            [
                "pressures.png",
                "volume.png",
                "pv_loop.png",
                "tawss_bullseye.png"
            ]
        );
        for path in &written {
            assert_eq!(path.parent().unwrap(), out);
            let bytes = std::fs::read(path).unwrap();
            let (w, h, bit_depth, colour_type) = png_header(&bytes);
            let expected = if path.ends_with("tawss_bullseye.png") {
                BULLSEYE_SIZE_PX
            } else {
                PLOT_SIZE_PX
            };
            assert_eq!((w, h), expected, "{}", path.display());
            assert_eq!((bit_depth, colour_type), (8, 2), "8-bit RGB");
        }
    }

    #[test]
    fn plot_without_map_writes_three_files() {
        let dir = tempfile::tempdir().unwrap();
        let sys = systole();
        let written = write_systole_plots(dir.path(), "synthetic", &sys.series(), None).unwrap();
        assert_eq!(written.len(), 3);
        assert!(!dir.path().join("tawss_bullseye.png").exists());
        for path in &written {
            png_header(&std::fs::read(path).unwrap());
        }
    }

    #[test]
    fn plot_single_sample_and_constant_fields() {
        let dir = tempfile::tempdir().unwrap();
        let one = SystoleSeries {
            time_s: &[0.1],
            lv_pressure_mmhg: &[10.0],
            aortic_pressure_mmhg: &[10.0],
            lv_volume_ml: &[100.0],
            outflow_ml_s: &[0.0],
            valve_open: &[true],
        };
        let map = EndocardialMap {
            angle_rad: &[0.0],
            depth: &[0.5],
            tawss_pa: &[0.0],
            threshold_pa: 0.0,
        };
        let written = write_systole_plots(dir.path(), "", &one, Some(&map)).unwrap();
        assert_eq!(written.len(), 4);
        for path in &written {
            png_header(&std::fs::read(path).unwrap());
        }
    }

    #[test]
    fn plot_shows_lines_and_valve_shading() {
        register_font().unwrap();
        let sys = systole();
        let s = sys.series();
        let rgb = Plot::Pressures(&s).render_rgb("test").unwrap();
        let count_in =
            |rgb: &[u8], c: RGBColor| rgb.chunks(3).filter(|p| *p == [c.0, c.1, c.2]).count();
        let count = |c: RGBColor| count_in(&rgb, c);
        // The valve is open for 190 of 300 ms: the shade covers a large part
        // of the plot; each line is a few hundred pixels long, two wide.
        assert!(count(VALVE_SHADE) > 50_000, "shade: {}", count(VALVE_SHADE));
        assert!(count(LVP_COLOUR) > 500, "LVP: {}", count(LVP_COLOUR));
        assert!(count(AOP_COLOUR) > 500, "AoP: {}", count(AOP_COLOUR));
        let mut closed = systole();
        closed.open.iter_mut().for_each(|o| *o = false);
        let rgb = Plot::Pressures(&closed.series())
            .render_rgb("test")
            .unwrap();
        assert_eq!(
            count_in(&rgb, VALVE_SHADE),
            0,
            "no shading while the valve stays closed"
        );
    }

    #[test]
    fn plot_bullseye_apex_low_base_high() {
        let surf = surface(apex_low_base_high);
        let rgb = render_bullseye(&surf.map(0.4));
        let w = BULLSEYE_SIZE_PX.0;
        let centre = pixel(&rgb, w, BULLSEYE.centre_px);
        let near_rim = pixel(&rgb, w, bullseye_pixel(0.97, 0.8));
        assert_ne!(centre, near_rim);
        assert_eq!(centre, colour_map(0.0), "apex (centre) holds the low end");
        assert_eq!(near_rim, colour_map(1.0), "base (rim) holds the high end");
        // Halfway out (depth 0.5) the field is midway between its extremes.
        let mid = pixel(&rgb, w, bullseye_pixel(0.5, 0.8));
        assert_ne!(mid, centre);
        assert_ne!(mid, near_rim);
    }

    #[test]
    fn plot_bullseye_angle_orientation_and_wrap() {
        // High TAWSS within 0.4 rad of angle 0, a band crossing the 2 pi seam.
        let band = |angle: f64, _depth: f64| {
            let gap = angle.rem_euclid(std::f64::consts::TAU);
            if gap.min(std::f64::consts::TAU - gap) < 0.4 {
                2.0
            } else {
                0.05
            }
        };
        let surf = surface(band);
        let rgb = render_bullseye(&surf.map(0.4));
        let w = BULLSEYE_SIZE_PX.0;
        let (high, low) = (colour_map(1.0), colour_map(0.0));
        let at = |angle: f64| pixel(&rgb, w, bullseye_pixel(0.6, angle));
        assert_eq!(at(0.0), high, "angle 0, to the right");
        assert_eq!(at(0.2), high);
        assert_eq!(at(-0.2), high, "just below the seam");
        assert_eq!(at(std::f64::consts::FRAC_PI_2), low, "angle pi/2, up");
        assert_eq!(at(std::f64::consts::PI), low);

        // Counter-clockwise: a band around pi/2 shows above the centre.
        let up = surface(|a, d| band(a - std::f64::consts::FRAC_PI_2, d));
        let rgb_up = render_bullseye(&up.map(0.4));
        let (cx, cy) = BULLSEYE.centre_px;
        let r = (0.6 * BULLSEYE.radius_px) as i32;
        assert_eq!(pixel(&rgb_up, w, (cx, cy - r)), high, "above the centre");
        assert_eq!(pixel(&rgb_up, w, (cx, cy + r)), low, "below the centre");

        // The same surface with angles in (-pi, pi] instead of [0, 2 pi)
        // gives the same image.
        let mut shifted = surface(band);
        for a in &mut shifted.angle_rad {
            if *a > std::f64::consts::PI {
                *a -= std::f64::consts::TAU;
            }
        }
        assert!(shifted.angle_rad.iter().any(|&a| a < 0.0));
        assert!(render_bullseye(&shifted.map(0.4)) == rgb);
    }

    #[test]
    fn plot_bullseye_sampler_matches_brute_force() {
        // Scattered vertices from a linear congruential generator.
        let mut state = 12345u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 500;
        let angle: Vec<f64> = (0..n).map(|_| 20.0 * uniform() - 10.0).collect();
        let depth: Vec<f64> = (0..n).map(|_| uniform()).collect();
        let tawss: Vec<f64> = (0..n).map(|_| 3.0 * uniform()).collect();
        let map = EndocardialMap {
            angle_rad: &angle,
            depth: &depth,
            tawss_pa: &tawss,
            threshold_pa: 0.4,
        };
        let sampler = BullseyeSampler::new(&map);
        let points: Vec<[f64; 2]> = (0..n).map(|k| bullseye_point(angle[k], depth[k])).collect();
        for _ in 0..2000 {
            let p = [2.0 * uniform() - 1.0, 2.0 * uniform() - 1.0];
            let mut d2: Vec<(f64, usize)> = points
                .iter()
                .enumerate()
                .map(|(k, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2), k))
                .collect();
            d2.sort_by(|a, b| a.0.total_cmp(&b.0));
            let nearest = &d2[..IDW_NEIGHBOURS];
            let expected = nearest.iter().map(|&(d, k)| tawss[k] / d).sum::<f64>()
                / nearest.iter().map(|&(d, _)| 1.0 / d).sum::<f64>();
            let got = sampler.value_at(p);
            assert!(
                (got - expected).abs() <= 1e-12 * expected.abs().max(1.0),
                "at {p:?}: {got} vs brute force {expected}"
            );
        }
        // On a vertex: its own value.
        assert_eq!(sampler.value_at(points[17]), tawss[17]);
    }

    #[test]
    fn plot_threshold_label_digits() {
        assert_eq!(three_significant(0.4), "0.400");
        assert_eq!(three_significant(12.5), "12.5");
        assert_eq!(three_significant(0.0025), "0.00250");
        assert_eq!(three_significant(1234.0), "1234");
        assert_eq!(three_significant(0.0), "0");
    }

    #[test]
    fn plot_valve_open_intervals() {
        let t = [0.0, 0.001, 0.002, 0.003, 0.004, 0.005];
        let open = [true, false, true, true, false, true];
        let iv = valve_open_intervals_ms(&t, &open);
        let expected = [(0.0, 0.5), (1.5, 3.5), (4.5, 5.0)];
        assert_eq!(iv.len(), expected.len());
        for ((a, b), (ea, eb)) in iv.iter().zip(expected) {
            assert!((a - ea).abs() < 1e-12 && (b - eb).abs() < 1e-12, "{iv:?}");
        }
        assert!(valve_open_intervals_ms(&t, &[false; 6]).is_empty());
    }

    /// Writes with bad input must fail with `check` and leave `dir` empty.
    fn expect_refusal(
        series: &SystoleSeries,
        map: Option<&EndocardialMap>,
        check: impl Fn(&PlotError) -> bool,
    ) -> String {
        let dir = tempfile::tempdir().unwrap();
        let err = write_systole_plots(dir.path(), "bad", series, map).unwrap_err();
        assert!(check(&err), "unexpected error: {err:?}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        err.to_string()
    }

    #[test]
    fn plot_rejects_mismatched_lengths() {
        let sys = systole();
        let mut s = sys.series();
        s.valve_open = &sys.open[..100];
        let msg = expect_refusal(&s, None, |e| {
            matches!(
                e,
                PlotError::LengthMismatch {
                    field: "valve_open",
                    len: 100,
                    reference: "time_s",
                    expected: 301
                }
            )
        });
        assert!(msg.contains("valve_open") && msg.contains("100") && msg.contains("301"));

        let surf = surface(apex_low_base_high);
        let mut m = surf.map(0.4);
        m.tawss_pa = &surf.tawss_pa[1..];
        expect_refusal(&sys.series(), Some(&m), |e| {
            matches!(
                e,
                PlotError::LengthMismatch {
                    field: "tawss_pa",
                    reference: "angle_rad",
                    ..
                }
            )
        });
    }

    #[test]
    fn plot_rejects_empty_series() {
        let empty = SystoleSeries {
            time_s: &[],
            lv_pressure_mmhg: &[],
            aortic_pressure_mmhg: &[],
            lv_volume_ml: &[],
            outflow_ml_s: &[],
            valve_open: &[],
        };
        let msg = expect_refusal(&empty, None, |e| {
            matches!(e, PlotError::Empty { field: "time_s" })
        });
        assert!(msg.contains("time_s"));
        let sys = systole();
        let m = EndocardialMap {
            angle_rad: &[],
            depth: &[],
            tawss_pa: &[],
            threshold_pa: 0.4,
        };
        expect_refusal(&sys.series(), Some(&m), |e| {
            matches!(e, PlotError::Empty { field: "angle_rad" })
        });
    }

    #[test]
    fn plot_rejects_nan_and_infinity() {
        let mut sys = systole();
        sys.volume[7] = f64::NAN;
        let msg = expect_refusal(&sys.series(), None, |e| {
            matches!(
                e,
                PlotError::NonFinite {
                    field: "lv_volume_ml",
                    index: 7,
                    ..
                }
            )
        });
        assert!(msg.contains("lv_volume_ml[7]"), "{msg}");

        let sys = systole();
        let mut surf = surface(apex_low_base_high);
        surf.tawss_pa[3] = f64::INFINITY;
        let msg = expect_refusal(&sys.series(), Some(&surf.map(0.4)), |e| {
            matches!(
                e,
                PlotError::NonFinite {
                    field: "tawss_pa",
                    index: 3,
                    ..
                }
            )
        });
        assert!(msg.contains("tawss_pa[3]"), "{msg}");

        let surf = surface(apex_low_base_high);
        expect_refusal(&sys.series(), Some(&surf.map(f64::NAN)), |e| {
            matches!(e, PlotError::Threshold { .. })
        });
    }

    #[test]
    fn plot_rejects_out_of_range_values() {
        let sys = systole();
        let mut surf = surface(apex_low_base_high);
        surf.depth[5] = 1.2;
        let msg = expect_refusal(&sys.series(), Some(&surf.map(0.4)), |e| {
            matches!(
                e,
                PlotError::OutOfRange {
                    field: "depth",
                    index: 5,
                    ..
                }
            )
        });
        assert!(msg.contains("depth[5]") && msg.contains("[0, 1]"), "{msg}");

        let mut surf = surface(apex_low_base_high);
        surf.tawss_pa[9] = -0.1;
        expect_refusal(&sys.series(), Some(&surf.map(0.4)), |e| {
            matches!(
                e,
                PlotError::OutOfRange {
                    field: "tawss_pa",
                    index: 9,
                    ..
                }
            )
        });

        let mut sys = systole();
        sys.time_s[42] = sys.time_s[41];
        let msg = expect_refusal(&sys.series(), None, |e| {
            matches!(
                e,
                PlotError::TimeNotIncreasing {
                    index: 42,
                    previous_index: 41,
                    ..
                }
            )
        });
        assert!(msg.contains("time_s[42]"), "{msg}");
    }
}
