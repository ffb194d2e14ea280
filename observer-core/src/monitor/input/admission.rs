//! Input admission: whether each sample may reach the observers, and what stands in for it
//! when it may not. A sample is checked against the limits, a plausible step from the last
//! valid one, and its channels' runs of repeated values (a repeating position or velocity is
//! replaced by its prediction). A rejected sample is bridged by the last valid one, up to
//! `max_bridged` in a row; beyond that, or at a stuck channel, the observers stop until a
//! valid sample restarts them.

use nalgebra::SVector;

use super::fault::{FaultReason, SampleFault, Signal};
use super::limits::SampleLimits;
use super::stuck::StuckChannels;
use crate::scalar::Scalar;

/// A valid input sample, which stands in for rejected ones.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Held<T: Scalar, const N: usize> {
    pub(crate) q: SVector<T, N>,
    pub(crate) qd: SVector<T, N>,
    pub(crate) tau: SVector<T, N>,
}

/// A repeating position and velocity replaced by their predictions, where they were.
pub(crate) type Predicted<T, const N: usize> = Option<(SVector<T, N>, SVector<T, N>)>;

/// What [`Admission::admit`] decided for a sample.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Admitted {
    /// The observers stop (or stay stopped): the output holds, with this fault.
    Stopped { fault: SampleFault },
    /// The sample, or the held one if `bridged`, goes through the observers; `restarted`:
    /// they were stopped and restart at it.
    Sample {
        bridged: bool,
        restarted: bool,
        fault: Option<SampleFault>,
    },
}

/// The admission's state: the limits, the stuck-channel runs, the last two valid samples and
/// the faults in a row. Allocation-free.
#[derive(Clone, Debug)]
pub(crate) struct Admission<T: Scalar, const N: usize> {
    limits: SampleLimits<T, N>,
    /// The runs of repeated values per channel and their predictions, kept only when
    /// `limits.stuck` checks a channel.
    stuck: Option<StuckChannels<T, N>>,
    /// Whether `held` holds a valid sample yet.
    has_valid: bool,
    /// The last two valid samples, `newest` the index of the last: it stands in for a
    /// rejected sample, and the one before says how fast the inputs were changing.
    held: [Held<T, N>; 2],
    newest: usize,
    /// Valid samples since the observers last (re)started, up to 2: whether the two held
    /// ones are consecutive samples of one segment.
    run_valid: u8,
    faults_in_row: u32,
    /// q and q̇ of the last sample, when it was rejected for a velocity or torque beyond the
    /// limits (its position plausible): the next may follow from it.
    after_limit: Option<(SVector<T, N>, SVector<T, N>)>,
    stopped: bool,
}

impl<T: Scalar, const N: usize> Admission<T, N> {
    /// Nothing admitted yet, under the default limits.
    pub(crate) fn new() -> Self {
        Self {
            limits: SampleLimits::default(),
            stuck: None,
            has_valid: false,
            held: [Held {
                q: SVector::zeros(),
                qd: SVector::zeros(),
                tau: SVector::zeros(),
            }; 2],
            newest: 0,
            run_valid: 0,
            faults_in_row: 0,
            after_limit: None,
            stopped: false,
        }
    }

    /// Replaces the limits (validated by the caller); the stuck-channel runs are kept only
    /// where the limits check a channel.
    pub(crate) fn set_limits(&mut self, limits: SampleLimits<T, N>) {
        self.limits = limits;
        self.stuck = (!limits.stuck.is_off()).then(StuckChannels::new);
    }

    /// The sample as the observers should take it: `None` where it is used as given, else
    /// the prediction of a repeating position or velocity; and the limits' verdict on it.
    #[inline(always)]
    pub(crate) fn check(
        &mut self,
        dt: T,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> (Predicted<T, N>, Option<SampleFault>) {
        let checked = self.limits.check(q, qd, tau);
        let repaired = match self.stuck.as_mut() {
            // A value the limits reject (a spike) never feeds a prediction.
            Some(s) => s.observe(&self.limits.stuck, dt, q, qd, tau, checked.is_none()),
            None => None,
        };
        match repaired {
            Some((q1, qd1)) => {
                let checked = self.limits.check(&q1, &qd1, tau);
                (Some((q1, qd1)), checked)
            }
            None => (None, checked),
        }
    }

    /// Decides for a sample (`checked` its [`Self::check`] verdict, `dt` the period) and
    /// updates the fault state: whether the observers stop, restart, or take it or the held
    /// sample.
    #[inline(always)]
    pub(crate) fn admit(
        &mut self,
        dt: T,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau_motor: &SVector<T, N>,
        checked: Option<SampleFault>,
    ) -> Admitted {
        let mut fault = checked;
        if let (None, Some(s)) = (fault, self.stuck.as_ref()) {
            fault = s.stuck(&self.limits.stuck);
        }
        if fault.is_none() && self.has_valid && !self.stopped {
            // Against the last valid sample, as many periods back as samples were bridged.
            let elapsed = dt * T::of_f64(f64::from(self.faults_in_row + 1));
            fault = self
                .limits
                .check_step(q, qd, &self.held().q, &self.held().qd, elapsed);
            // A sample rejected for its speed or torque alone (a collision's spike beyond
            // limits set too low) moved the arm as its velocity said; against the last valid
            // sample the next one then looks like a position glitch, and every one after it,
            // until the observers stop. It follows from that sample: it is none.
            if let (Some(_), Some((q0, qd0))) = (fault, self.after_limit.as_ref()) {
                if self.limits.check_step(q, qd, q0, qd0, dt).is_none() {
                    fault = None;
                }
            }
        }
        self.after_limit = match fault {
            Some(f)
                if f.reason == FaultReason::Limit
                    && f.signal != Signal::Position
                    && q.iter().chain(qd.iter()).all(|x| x.is_finite()) =>
            {
                Some((*q, *qd))
            }
            _ => None,
        };
        let mut restarted = false;
        let bridged = match fault.as_mut() {
            None => {
                self.faults_in_row = 0;
                if self.stopped {
                    // Restart after an outage (the caller restarts the observers).
                    self.stopped = false;
                    restarted = true;
                    self.run_valid = 0;
                }
                // Field by field: three small copies the compiler inlines, into the older
                // slot.
                self.newest ^= 1;
                let h = &mut self.held[self.newest];
                h.q = *q;
                h.qd = *qd;
                h.tau = *tau_motor;
                self.run_valid = (self.run_valid + 1).min(2);
                self.has_valid = true;
                false
            }
            Some(f)
                if self.has_valid
                    && !self.stopped
                    && f.reason != FaultReason::Stuck
                    && self.faults_in_row < self.limits.max_bridged =>
            {
                self.faults_in_row += 1;
                f.bridged = true;
                true
            }
            Some(f) => {
                // Too many in a row (or nothing valid yet), or a stuck channel: stop the
                // observers, hold the output. A stuck channel is found only after its run
                // exceeds the limit, so the samples before were already filtered with the
                // frozen value; holding would keep their error in the filters, a restart
                // when the channel moves again clears it.
                f.bridged = false;
                self.stopped = true;
                return Admitted::Stopped { fault: *f };
            }
        };
        Admitted::Sample {
            bridged,
            restarted,
            fault,
        }
    }

    /// The last valid sample.
    #[inline(always)]
    pub(crate) fn held(&self) -> &Held<T, N> {
        &self.held[self.newest]
    }

    /// The valid sample before the last, where both belong to one run of the observers.
    #[inline(always)]
    pub(crate) fn held_before(&self) -> Option<&Held<T, N>> {
        (self.run_valid >= 2).then(|| &self.held[self.newest ^ 1])
    }

    /// A gap ended a segment: the observers stop, and restart at the next valid sample.
    pub(crate) fn stop(&mut self) {
        self.stopped = true;
        self.faults_in_row = 0;
        if let Some(s) = self.stuck.as_mut() {
            s.restart();
        }
    }

    /// Back to nothing admitted, under the same limits.
    pub(crate) fn reset(&mut self) {
        if let Some(s) = self.stuck.as_mut() {
            s.restart();
        }
        self.has_valid = false;
        self.run_valid = 0;
        self.faults_in_row = 0;
        self.after_limit = None;
        self.stopped = false;
    }
}
