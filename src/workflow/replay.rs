//! A log through any monitor, into episodes and faults.

use observer_core::{
    CollisionMonitor, ConfigError, ConvolutionFilter, Episode, JointFriction, MonitorOutput,
    ObserverDynamics, SampleFault,
};

use crate::log::Sample;

/// What a replay produced.
#[derive(Clone, Debug, Default)]
pub struct Replay<const N: usize> {
    /// Every episode, in order, on the log's clock (one still open at the end of the log is
    /// closed there).
    pub episodes: Vec<Episode<f64, N>>,
    /// Rejected samples: (sample index, fault).
    pub faults: Vec<(usize, SampleFault)>,
}

/// Replays a log through a monitor, whatever its dynamics, friction and filters, from its
/// state after construction ([`CollisionMonitor::reset`]) and on the log's clock (the
/// monitor's start time is the first sample's).
///
/// # Errors
/// [`ConfigError`] if the first time stamp is not finite.
pub fn replay<D, Fr, L, B, const OL: usize, const OB: usize, const N: usize>(
    monitor: &mut CollisionMonitor<f64, D, Fr, L, B, OL, OB, N>,
    log: &[Sample<N>],
) -> Result<Replay<N>, ConfigError>
where
    D: ObserverDynamics<f64, N>,
    Fr: JointFriction<f64, N>,
    L: ConvolutionFilter<f64, OL>,
    B: ConvolutionFilter<f64, OB>,
{
    replay_into(monitor, log, |_, _| {})
}

/// As [`replay`], handing every sample with its output to `sink` as well (a report's traces).
///
/// # Errors
/// As [`replay`].
pub fn replay_into<D, Fr, L, B, const OL: usize, const OB: usize, const N: usize>(
    monitor: &mut CollisionMonitor<f64, D, Fr, L, B, OL, OB, N>,
    log: &[Sample<N>],
    mut sink: impl FnMut(&Sample<N>, &MonitorOutput<f64, N>),
) -> Result<Replay<N>, ConfigError>
where
    D: ObserverDynamics<f64, N>,
    Fr: JointFriction<f64, N>,
    L: ConvolutionFilter<f64, OL>,
    B: ConvolutionFilter<f64, OB>,
{
    monitor.reset();
    if let Some(first) = log.first() {
        monitor.set_start_time(first.t)?;
    }
    let mut out = Replay {
        episodes: Vec::new(),
        faults: Vec::new(),
    };
    let mut k = 0;
    monitor.step_block(log, |s, o| {
        sink(s, o);
        if let Some(f) = o.fault {
            out.faults.push((k, f));
        }
        if let Some(e) = o.closed {
            out.episodes.push(e);
        }
        k += 1;
    });
    out.episodes.extend(monitor.finish());
    Ok(out)
}
