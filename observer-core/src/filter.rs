//! One discrete filter on one signal — what `scipy.signal.lfilter` does — and the translation
//! of the common scipy.signal calls.
//!
//! | scipy.signal | tauwatch |
//! | --- | --- |
//! | `b, a = butter(4, wc, analog=True)` | `transfer_function! { B4 { wc } = butterworth(4, wc); }` |
//! | `bessel(n, wc, analog=True, norm='phase')`, `cheby1(n, rp, wc, analog=True)` | `bessel(n, wc)`, `chebyshev1(n, rp, wc)` in the macro |
//! | `butter(n, [w1, w2], 'bandpass', analog=True)` | `butterworth_bandpass(n, w1, w2)` in the macro |
//! | `A, B, C, D = tf2ss(b, a)` | `f.companion_state_space()` (the same controller canonical form); `f.state_space()` is what filters are discretized from (the same form up to 2 poles, a cascade of sections from 3) |
//! | `cont2discrete((b, a), dt, method="bilinear")` | `f.state_space().discretize(dt, Discretization::Bilinear)` |
//! | `num_z, den_z` of `cont2discrete` | [`scipy_tf_discrete`] (highest power first, leading 1) |
//! | `b, a` of a continuous F | [`scipy_tf`] |
//! | `y = lfilter(num_z, den_z, x)` | `Filter::new(d).filter(&x)` or [`Filter::process`] per sample |
//!
//! ```
//! use observer_core::filter::{scipy_tf, scipy_tf_discrete, Filter};
//! use observer_core::{transfer_function, Discretization, TransferFunction};
//!
//! transfer_function! {
//!     /// scipy: b, a = butter(2, wc, analog=True)
//!     pub Butter2 { wc } = butterworth(2, wc);
//! }
//! let f = Butter2::new(2.0 * std::f64::consts::PI * 19.5);
//! let (b, a) = scipy_tf(&f);                         // [wc²], [1, √2·wc, wc²]
//! assert_eq!(a[0], 1.0);
//! let ss = f.companion_state_space();                // tf2ss(b, a)
//! let d = ss.discretize(1e-3, Discretization::Bilinear).unwrap(); // cont2discrete(…, "bilinear")
//! let (num_z, den_z) = scipy_tf_discrete(&d);
//! assert_eq!((num_z.len(), den_z.len()), (3, 3));
//! let mut filter = Filter::new(d);                   // lfilter(num_z, den_z, x)
//! let y = filter.filter(&[1.0; 100]);
//! assert!((y[99] - 1.0).abs() < 0.05);               // unit DC gain
//! assert_eq!(b.len(), 1);
//! ```

use nalgebra::SVector;

use crate::discretize::Discretization;
use crate::discretize::DiscretizeError;
use crate::filter_bank::ChannelFilter;
use crate::filter_bank::FilterBank;
use crate::filter_bank::NoSteadyState;
use crate::scalar::Scalar;
use crate::state_space::DiscreteStateSpace;
use crate::transfer::TransferFunction;

/// A single-channel discrete filter.
#[derive(Clone, Copy, Debug)]
pub struct Filter<T: Scalar, const N: usize> {
    bank: FilterBank<T, N, 1>,
}

impl<T: Scalar, const N: usize> Filter<T, N> {
    /// A filter in the zero state (scipy's `lfilter` default initial conditions).
    pub fn new(design: DiscreteStateSpace<T, N>) -> Self {
        Self {
            bank: FilterBank::new(design),
        }
    }

    /// Discretizes `f` at `dt` with `method`.
    ///
    /// # Errors
    /// [`DiscretizeError`] for a bad period or parameters.
    pub fn design<F: TransferFunction<T, N>>(
        f: &F,
        dt: T,
        method: Discretization<T>,
    ) -> Result<Self, DiscretizeError> {
        Ok(Self::new(f.state_space().discretize(dt, method)?))
    }

    /// One sample in, one out. Allocation-free.
    #[inline]
    pub fn process(&mut self, x: T) -> T {
        self.bank.step(&SVector::<T, 1>::new(x))[0]
    }

    /// Filters `input` into `output` (the shorter length is processed; returns it).
    /// Allocation-free.
    pub fn process_slice(&mut self, input: &[T], output: &mut [T]) -> usize {
        let n = input.len().min(output.len());
        for (x, y) in input.iter().zip(output.iter_mut()) {
            *y = self.process(*x);
        }
        n
    }

    /// Filters a whole signal (allocates the output).
    #[cfg(feature = "std")]
    pub fn filter(&mut self, input: &[T]) -> Vec<T> {
        input.iter().map(|&x| self.process(x)).collect()
    }

    /// Back to the zero state.
    pub fn reset(&mut self) {
        self.bank.reset();
    }

    /// The state a constant input `x` held forever leaves (scipy's `lfilter_zi` × x).
    ///
    /// # Errors
    /// [`NoSteadyState`] for a pole at z = 1.
    pub fn reset_to_steady_state(&mut self, x: T) -> Result<(), NoSteadyState> {
        self.bank.reset_to_steady_state(&SVector::<T, 1>::new(x))
    }

    /// The discrete design.
    pub fn design_ref(&self) -> &DiscreteStateSpace<T, N> {
        self.bank.design()
    }
}

/// F(s) in scipy's layout: `(b, a)`, highest power of s first, `a[0] = 1`, and the leading
/// zeros of `b` stripped, as `scipy.signal.normalize` (and so `butter(…, analog=True)`) returns
/// them: `K/(s+K)` is `([K], [1, K])`.
#[cfg(feature = "std")]
pub fn scipy_tf<T: Scalar, const N: usize, F: TransferFunction<T, N>>(f: &F) -> (Vec<T>, Vec<T>) {
    let a_tail = f.denominator();
    let b_tail = f.numerator();
    let d = f.feedthrough();
    let mut a = vec![T::one()];
    a.extend(a_tail);
    let mut b = vec![d];
    for i in 0..N {
        b.push(b_tail[i] + d * a_tail[i]);
    }
    while b.len() > 1 && b[0] == T::zero() {
        b.remove(0);
    }
    (b, a)
}

/// H(z) in scipy's layout (`cont2discrete`'s `num_z`, `den_z`): highest power of z first,
/// `den[0] = 1`, `num` of the same length.
#[cfg(feature = "std")]
pub fn scipy_tf_discrete<T: Scalar, const N: usize>(
    d: &DiscreteStateSpace<T, N>,
) -> (Vec<T>, Vec<T>) {
    let tf = d.transfer_function();
    let mut num = vec![tf.num_lead];
    num.extend(tf.num);
    let mut den = vec![T::one()];
    den.extend(tf.den);
    (num, den)
}
