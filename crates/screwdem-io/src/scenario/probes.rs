//! `[probes]`: where and how an extruder run measures (SPEC §3). Every key has a default that
//! follows the paper, so an extruder scenario measures everything without this table.
//!
//! Positions along the screw are given in barrel diameters downstream of the feed opening
//! (s/D, negative inside it); slab thicknesses and bin widths in barrel diameters; the
//! transducer diameter in metres; times in seconds.

use super::error::KeyPath;
use super::extruder::ExtruderInfo;
use super::resolve::Ctx;
use super::{ScenarioError, raw::RawProbes};

/// Default velocity plane (paper §2.6: 2.5 L/D forward of the feed opening).
const VELOCITY_PLANE: f64 = 2.5;
/// Default transducer planes (paper Fig. 5).
const PRESSURE_PLANES: [f64; 3] = [3.0, 4.0, 5.0];
/// Default temperature plane (paper §2.6, Figs. 11–12).
const TEMPERATURE_PLANE: f64 = 4.0;
/// Default RTD and throughput planes (paper §3.4: s = 0 and every 1 L/D to 4 L/D).
const RTD_PLANES: [f64; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];
/// Default transducer diameter (m): a commercial melt-pressure transducer face. The paper does
/// not give it; docs/validation.md reports the sensitivity.
const TRANSDUCER_DIAMETER: f64 = 0.006;
/// Default further face diameters (m) measured beside it at the same planes: the sensitivity of
/// the pressure to the face the paper does not give comes from every run, not from extra runs.
const COMPARED_TRANSDUCER_DIAMETERS: [f64; 2] = [0.004, 0.010];
/// Samples per screw revolution (paper: pressure 10 times per revolution). The default interval
/// adds 1/bins of a sample per revolution (10.1 per revolution with 10 bins): exactly 10 would
/// put every revolution's samples at the same 10 flight positions under the transducer, and
/// bins between them, next to the flights, would stay empty; the detuned samples sweep the
/// whole channel every `bins` revolutions.
const SAMPLES_PER_REVOLUTION: f64 = 10.0;
/// Snapshot pictures (paper Figs. 3–4: 8 images 0.5 s apart from the tracer injection).
const SNAPSHOTS: usize = 8;
const SNAPSHOT_SPACING: f64 = 0.5;

/// Where tracers are tagged (paper §3.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Injection {
    /// A horizontal layer of pellets across the feed throat.
    FeedThroat,
    /// The pellets in the screw channel just beyond the feed opening.
    ScrewChannel,
}

impl Injection {
    /// The name used in the scenario and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Injection::FeedThroat => "feed_throat",
            Injection::ScrewChannel => "screw_channel",
        }
    }

    /// Tracer tag given to the pellets of this injection (1 and 2).
    pub fn tag(self) -> u32 {
        match self {
            Injection::FeedThroat => 1,
            Injection::ScrewChannel => 2,
        }
    }
}

/// A thin slab normal to the axis, divided into cross-channel bins.
#[derive(Clone, Debug, PartialEq)]
pub struct SlabSpec {
    pub plane_s_d: f64,
    /// Slab thickness along z (m).
    pub thickness: f64,
    pub x_bins: usize,
    /// Depth bins (1 for the velocity profiles).
    pub y_bins: usize,
}

/// Barrel-top pressure transducers.
#[derive(Clone, Debug, PartialEq)]
pub struct PressureSpec {
    pub planes_s_d: Vec<f64>,
    /// Transducer face diameter (m).
    pub diameter: f64,
    /// Further face diameters measured at the same planes and bins (m).
    pub compare_diameters: Vec<f64>,
    pub bins: usize,
}

/// Residence-time tracers.
#[derive(Clone, Debug, PartialEq)]
pub struct RtdSpec {
    pub planes_s_d: Vec<f64>,
    /// Time of tagging (s).
    pub inject_at: f64,
    pub injections: Vec<Injection>,
    /// Feed-throat layer: y range (m).
    pub layer: [f64; 2],
    /// Screw-channel tracers: s range (m downstream of the opening).
    pub channel: [f64; 2],
}

/// Velocity map of the feed throat's mid-plane x = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct ThroatSpec {
    /// Square bin size in (z, y) (m).
    pub bin: f64,
    /// Slab thickness in x (m).
    pub thickness: f64,
    /// Mapped y range (m): from the bottom of the barrel to the throat's top.
    pub y_range: [f64; 2],
    /// Mapped z range (m): the opening.
    pub z_range: [f64; 2],
}

/// Everything the probes need, resolved to SI.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSpec {
    /// Sampling interval (s).
    pub interval: f64,
    /// Start of the averaging window (s).
    pub average_from: f64,
    pub velocity: SlabSpec,
    pub pressure: PressureSpec,
    pub temperature: SlabSpec,
    /// `None` for a periodic section (no inflow to tag).
    pub rtd: Option<RtdSpec>,
    /// Planes for the throughput series (empty for a periodic section).
    pub throughput_planes_s_d: Vec<f64>,
    /// Axial bin of the fill degree (m).
    pub fill_bin: f64,
    /// `None` for a periodic section.
    pub throat: Option<ThroatSpec>,
    /// Times of the snapshot pictures (s).
    pub snapshots: Vec<f64>,
}

fn count(ctx: &Ctx, path: &KeyPath, v: Option<i64>, default: usize) -> Result<usize, ScenarioError> {
    match v {
        None => Ok(default),
        Some(n) if (1..=1000).contains(&n) => Ok(n as usize),
        Some(n) => Err(ctx.err(path, format!("got {n}; the number of bins must be within 1–1000"))),
    }
}

/// Resolves `[probes]` (absent: all defaults) for an extruder of `info` run for `duration` s.
pub(super) fn probes(
    ctx: &Ctx,
    raw: Option<&RawProbes>,
    info: &ExtruderInfo,
    duration: f64,
) -> Result<ProbeSpec, ScenarioError> {
    let empty = RawProbes::default();
    let raw = raw.unwrap_or(&empty);
    let p = KeyPath::root().key("probes");
    let d = info.barrel_diameter;
    let (s_min, s_max) = match info.periodic_leads {
        Some(leads) => (0.0, leads as f64 * info.lead / d),
        None => (-2.0 * info.opening_end / d, (info.barrel_end - info.opening_end) / d),
    };
    let mid = 0.5 * (s_min + s_max);
    let periodic = info.periodic_leads.is_some();
    // A shortened machine may end before a paper default: defaults outside the screw fall back
    // to the middle of the conveying zone (or are left out of a list); given planes must fit.
    let conveying_mid = if periodic { mid } else { 0.5 * s_max.max(0.0) };
    let fits = |s: f64| (s_min..=s_max).contains(&s);
    let plane = |path: KeyPath, v: Option<f64>, default: f64| -> Result<f64, ScenarioError> {
        let s = match v {
            Some(s) => s,
            None if periodic => mid,
            None if fits(default) => default,
            None => conveying_mid,
        };
        if fits(s) {
            Ok(s)
        } else {
            Err(ctx.err(&path, format!("got {s} D; a plane must lie within the screw, s = {s_min:.3}–{s_max:.3} D")))
        }
    };
    let planes = |path: KeyPath, v: Option<&Vec<f64>>, default: &[f64]| -> Result<Vec<f64>, ScenarioError> {
        match v {
            Some(l) if l.is_empty() => Err(ctx.err(&path, "give at least one plane")),
            Some(l) => l.iter().enumerate().map(|(k, &s)| plane(path.index(k), Some(s), s)).collect(),
            None if periodic => Ok(vec![mid]),
            None => {
                let inside: Vec<f64> = default.iter().copied().filter(|&s| fits(s)).collect();
                Ok(if inside.is_empty() { vec![conveying_mid] } else { inside })
            }
        }
    };
    let thickness = |path: KeyPath, v: Option<f64>| -> Result<f64, ScenarioError> {
        Ok(ctx.positive(&path, v.unwrap_or(0.1), "D")? * d)
    };

    let omega_rev = info.screw_rpm / 60.0;
    let pressure_bins = count(ctx, &p.key("pressure").key("bins"), raw.pressure.as_ref().and_then(|p| p.bins), 10)?;
    let interval = match raw.interval {
        Some(v) => ctx.positive(&p.key("interval"), v, "s")?,
        None if omega_rev > 0.0 => 1.0 / ((SAMPLES_PER_REVOLUTION + 1.0 / pressure_bins as f64) * omega_rev),
        None => duration / 100.0,
    };
    let average_from = match raw.average_from {
        Some(v) => {
            let t = ctx.non_negative(&p.key("average_from"), v, "the start of the averaging window")?;
            if t >= duration {
                return Err(ctx.err(
                    &p.key("average_from"),
                    format!("got {t} s; it must be before the end of the run, {duration} s"),
                ));
            }
            t
        }
        None => 0.5 * duration,
    };

    let v = raw.velocity.as_ref();
    let vp = p.key("velocity");
    let velocity = SlabSpec {
        plane_s_d: plane(vp.key("plane"), v.and_then(|v| v.plane), VELOCITY_PLANE)?,
        thickness: thickness(vp.key("thickness"), v.and_then(|v| v.thickness))?,
        x_bins: count(ctx, &vp.key("bins"), v.and_then(|v| v.bins), 10)?,
        y_bins: 1,
    };
    let t = raw.temperature.as_ref();
    let tp = p.key("temperature");
    let temperature = SlabSpec {
        plane_s_d: plane(tp.key("plane"), t.and_then(|t| t.plane), TEMPERATURE_PLANE)?,
        thickness: thickness(tp.key("thickness"), t.and_then(|t| t.thickness))?,
        x_bins: count(ctx, &tp.key("x_bins"), t.and_then(|t| t.x_bins), 10)?,
        y_bins: count(ctx, &tp.key("y_bins"), t.and_then(|t| t.y_bins), 5)?,
    };
    let pr = raw.pressure.as_ref();
    let pp = p.key("pressure");
    let diameter = match pr.and_then(|p| p.diameter) {
        Some(v) => ctx.positive(&pp.key("diameter"), v, "m")?,
        None => TRANSDUCER_DIAMETER,
    };
    let face_fits = |key: &KeyPath, v: f64| {
        if v >= d {
            Err(ctx.err(key, format!("got {v} m; the transducer must be smaller than the barrel diameter {d} m")))
        } else {
            Ok(v)
        }
    };
    let diameter = face_fits(&pp.key("diameter"), diameter)?;
    let compare_diameters = match pr.and_then(|p| p.compare_diameters.as_ref()) {
        Some(list) => list
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let key = pp.key("compare_diameters").index(k);
                face_fits(&key, ctx.positive(&key, v, "m")?)
            })
            .collect::<Result<Vec<f64>, _>>()?,
        None => COMPARED_TRANSDUCER_DIAMETERS.to_vec(),
    };
    let pressure = PressureSpec {
        planes_s_d: planes(pp.key("planes"), pr.and_then(|p| p.planes.as_ref()), &PRESSURE_PLANES)?,
        diameter,
        compare_diameters,
        bins: pressure_bins,
    };

    let rp = p.key("rtd");
    let r = raw.rtd.as_ref();
    let rtd = match (periodic, info.feed_throat) {
        (false, Some(throat)) => {
            let inject_at = match r.and_then(|r| r.inject_at) {
                Some(t) => {
                    let t = ctx.non_negative(&rp.key("inject_at"), t, "the tagging time")?;
                    if t >= duration {
                        return Err(ctx.err(
                            &rp.key("inject_at"),
                            format!("got {t} s; tag before the end of the run, {duration} s"),
                        ));
                    }
                    t
                }
                None => average_from,
            };
            let injections = match r.and_then(|r| r.injections.as_ref()) {
                None => vec![Injection::FeedThroat, Injection::ScrewChannel],
                Some(list) if list.is_empty() => {
                    return Err(
                        ctx.err(&rp.key("injections"), "give at least one of \"feed_throat\", \"screw_channel\"")
                    );
                }
                Some(list) => list
                    .iter()
                    .enumerate()
                    .map(|(k, name)| match name.as_str() {
                        "feed_throat" => Ok(Injection::FeedThroat),
                        "screw_channel" => Ok(Injection::ScrewChannel),
                        other => Err(ctx.err(
                            &rp.key("injections").index(k),
                            format!("got \"{other}\"; valid: \"feed_throat\", \"screw_channel\""),
                        )),
                    })
                    .collect::<Result<_, _>>()?,
            };
            let rb = 0.5 * d;
            let layer_height = r.and_then(|r| r.layer_height).unwrap_or(0.5 * (throat.top - rb) / d);
            let layer_y = rb
                + ctx.non_negative(&rp.key("layer_height"), layer_height, "the layer height above the barrel top")? * d;
            if layer_y >= throat.top {
                return Err(ctx.err(
                    &rp.key("layer_height"),
                    format!(
                        "got {layer_height} D; the layer must lie in the throat, below {:.3} D above the barrel top",
                        (throat.top - rb) / d
                    ),
                ));
            }
            let layer_t = thickness(rp.key("layer_thickness"), r.and_then(|r| r.layer_thickness))?;
            let channel_len =
                ctx.positive(&rp.key("channel_length"), r.and_then(|r| r.channel_length).unwrap_or(0.5), "D")? * d;
            Some(RtdSpec {
                planes_s_d: planes(rp.key("planes"), r.and_then(|r| r.planes.as_ref()), &RTD_PLANES)?,
                inject_at,
                injections,
                layer: [layer_y - 0.5 * layer_t, layer_y + 0.5 * layer_t],
                channel: [0.0, channel_len],
            })
        }
        _ => {
            if r.is_some() {
                return Err(ctx.err(&rp, "a periodic section has no inflow to tag: leave out [probes.rtd]"));
            }
            None
        }
    };
    let throughput_planes_s_d = if periodic {
        if raw.throughput.is_some() {
            return Err(ctx.err(
                &p.key("throughput"),
                "a periodic section has no net flow through a plane: leave out [probes.throughput]",
            ));
        }
        Vec::new()
    } else {
        let tp = p.key("throughput");
        planes(tp.key("planes"), raw.throughput.as_ref().and_then(|t| t.planes.as_ref()), &RTD_PLANES)?
    };
    let fill_bin =
        ctx.positive(&p.key("fill").key("bin"), raw.fill.as_ref().and_then(|f| f.bin).unwrap_or(0.25), "D")? * d;
    let throat = match info.feed_throat {
        Some(throat) => {
            let th = raw.throat.as_ref();
            let tp = p.key("throat");
            Some(ThroatSpec {
                bin: ctx.positive(&tp.key("bin"), th.and_then(|t| t.bin).unwrap_or(0.125), "D")? * d,
                thickness: thickness(tp.key("thickness"), th.and_then(|t| t.thickness))?,
                y_range: [-0.5 * d, throat.top],
                z_range: [-0.5 * throat.length, 0.5 * throat.length],
            })
        }
        None => {
            if raw.throat.is_some() {
                return Err(
                    ctx.err(&p.key("throat"), "a periodic section has no feed throat: leave out [probes.throat]")
                );
            }
            None
        }
    };
    let snapshots = match raw.snapshots.as_ref() {
        Some(s) => s
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                let path = p.key("snapshots").index(k);
                let t = ctx.non_negative(&path, t, "a snapshot time")?;
                if t > duration {
                    return Err(ctx.err(&path, format!("got {t} s; snapshots must be within the run, 0–{duration} s")));
                }
                Ok(t)
            })
            .collect::<Result<_, _>>()?,
        None => {
            let start = rtd.as_ref().map_or(average_from, |r| r.inject_at);
            let spacing = SNAPSHOT_SPACING.min((duration - start) / SNAPSHOTS as f64);
            (0..SNAPSHOTS).map(|k| start + k as f64 * spacing).collect()
        }
    };
    Ok(ProbeSpec {
        interval,
        average_from,
        velocity,
        pressure,
        temperature,
        rtd,
        throughput_planes_s_d,
        fill_bin,
        throat,
        snapshots,
    })
}
