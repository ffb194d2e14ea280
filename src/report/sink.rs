//! Where a run's results go: one trait a session's driver feeds as it steps, so every report
//! (the residual CSV, the events JSON, JSON lines, the PNG plot, the summary, the score) is
//! written in the one pass over a log, and a front end picks the ones it wants by handing
//! them over together (a tuple, an `Option`, a `Vec` of boxes).

use nalgebra::SVector;
use observer_core::{Episode, Event, MonitorOutput};

use super::{LogReplay, ReportError};
use crate::log::Sample;

/// A consumer of a run: each stepped sample, each event and episode as it happens, and the
/// run's summary at its end. Every method has a default that does nothing.
pub trait Sink<const N: usize> {
    /// One stepped sample and the monitor's output for it; `truth` is the true external
    /// torque where it is known (a simulation).
    ///
    /// # Errors
    /// [`ReportError`] when the sink cannot write.
    fn sample(
        &mut self,
        _s: &Sample<N>,
        _o: &MonitorOutput<f64, N>,
        _truth: Option<&SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        Ok(())
    }

    /// An event the supervisor decided (a contact or collision's detection, a change of its
    /// kind or isolation; its `t_detect` says when).
    ///
    /// # Errors
    /// [`ReportError`] when the sink cannot write.
    fn event(&mut self, _e: &Event<f64, N>) -> Result<(), ReportError> {
        Ok(())
    }

    /// An episode that closed (or the one still open when the run ended, closed there).
    ///
    /// # Errors
    /// [`ReportError`] when the sink cannot write.
    fn episode(&mut self, _e: &Episode<f64, N>) -> Result<(), ReportError> {
        Ok(())
    }

    /// The run ended: what it gave (samples, episodes, repairs, rejected samples).
    ///
    /// # Errors
    /// [`ReportError`] when the sink cannot complete its output.
    fn finish(&mut self, _run: &LogReplay<N>) -> Result<(), ReportError> {
        Ok(())
    }

    /// One monitor output handed on as the sample, its event and its closed episode.
    ///
    /// # Errors
    /// The first error of the three.
    fn output(
        &mut self,
        s: &Sample<N>,
        o: &MonitorOutput<f64, N>,
        truth: Option<&SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        self.sample(s, o, truth)?;
        if let Some(e) = &o.event {
            self.event(e)?;
        }
        match &o.closed {
            Some(e) => self.episode(e),
            None => Ok(()),
        }
    }
}

/// The sink that takes nothing.
impl<const N: usize> Sink<N> for () {}

/// A sink behind a reference or a box is that sink.
macro_rules! deref_sink {
    ($t:ty) => {
        impl<const N: usize, S: Sink<N> + ?Sized> Sink<N> for $t {
            fn sample(
                &mut self,
                s: &Sample<N>,
                o: &MonitorOutput<f64, N>,
                truth: Option<&SVector<f64, N>>,
            ) -> Result<(), ReportError> {
                (**self).sample(s, o, truth)
            }
            fn event(&mut self, e: &Event<f64, N>) -> Result<(), ReportError> {
                (**self).event(e)
            }
            fn episode(&mut self, e: &Episode<f64, N>) -> Result<(), ReportError> {
                (**self).episode(e)
            }
            fn finish(&mut self, run: &LogReplay<N>) -> Result<(), ReportError> {
                (**self).finish(run)
            }
        }
    };
}

deref_sink!(&mut S);
deref_sink!(Box<S>);

/// A sink that may be absent (`None` takes nothing).
impl<const N: usize, S: Sink<N>> Sink<N> for Option<S> {
    fn sample(
        &mut self,
        s: &Sample<N>,
        o: &MonitorOutput<f64, N>,
        truth: Option<&SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        self.as_mut().map_or(Ok(()), |x| x.sample(s, o, truth))
    }
    fn event(&mut self, e: &Event<f64, N>) -> Result<(), ReportError> {
        self.as_mut().map_or(Ok(()), |x| x.event(e))
    }
    fn episode(&mut self, e: &Episode<f64, N>) -> Result<(), ReportError> {
        self.as_mut().map_or(Ok(()), |x| x.episode(e))
    }
    fn finish(&mut self, run: &LogReplay<N>) -> Result<(), ReportError> {
        self.as_mut().map_or(Ok(()), |x| x.finish(run))
    }
}

/// Every sink of a list, in order.
impl<const N: usize, S: Sink<N>> Sink<N> for Vec<S> {
    fn sample(
        &mut self,
        s: &Sample<N>,
        o: &MonitorOutput<f64, N>,
        truth: Option<&SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        self.iter_mut().try_for_each(|x| x.sample(s, o, truth))
    }
    fn event(&mut self, e: &Event<f64, N>) -> Result<(), ReportError> {
        self.iter_mut().try_for_each(|x| x.event(e))
    }
    fn episode(&mut self, e: &Episode<f64, N>) -> Result<(), ReportError> {
        self.iter_mut().try_for_each(|x| x.episode(e))
    }
    fn finish(&mut self, run: &LogReplay<N>) -> Result<(), ReportError> {
        self.iter_mut().try_for_each(|x| x.finish(run))
    }
}

/// Tuples of sinks, each fed in order.
macro_rules! tuple_sink {
    ($($s:ident . $k:tt),+) => {
        impl<const N: usize, $($s: Sink<N>),+> Sink<N> for ($($s,)+) {
            fn sample(
                &mut self,
                s: &Sample<N>,
                o: &MonitorOutput<f64, N>,
                truth: Option<&SVector<f64, N>>,
            ) -> Result<(), ReportError> {
                $(self.$k.sample(s, o, truth)?;)+
                Ok(())
            }
            fn event(&mut self, e: &Event<f64, N>) -> Result<(), ReportError> {
                $(self.$k.event(e)?;)+
                Ok(())
            }
            fn episode(&mut self, e: &Episode<f64, N>) -> Result<(), ReportError> {
                $(self.$k.episode(e)?;)+
                Ok(())
            }
            fn finish(&mut self, run: &LogReplay<N>) -> Result<(), ReportError> {
                $(self.$k.finish(run)?;)+
                Ok(())
            }
        }
    };
}

tuple_sink!(A.0, B.1);
tuple_sink!(A.0, B.1, C.2);
tuple_sink!(A.0, B.1, C.2, D.3);

/// A closure as a sink: it gets every stepped sample with its output (`Each(|s, o| …)`).
#[derive(Clone, Copy, Debug)]
pub struct Each<F>(pub F);

impl<const N: usize, F: FnMut(&Sample<N>, &MonitorOutput<f64, N>)> Sink<N> for Each<F> {
    fn sample(
        &mut self,
        s: &Sample<N>,
        o: &MonitorOutput<f64, N>,
        _truth: Option<&SVector<f64, N>>,
    ) -> Result<(), ReportError> {
        (self.0)(s, o);
        Ok(())
    }
}
