//! The filters, one line of [`transfer_function!`] each: F(s) or a design function, turned into
//! a state space and its derivative ḟ at compile time.

use observer_core::transfer_function;

transfer_function! {
    /// First-order low-pass K/(s + K) (Eq. 16 with α = β = K): the LPOB filter.
    pub LowPass1 { k } = k / (s + k);

    /// First-order high-pass s/(s + K): biproper, a section for series compositions only.
    #[biproper]
    pub HighPass1 { k } = s / (s + k);

    /// Band-pass K1/(s + K1) · s/(s + K2) (Eq. 21; = Eq. 23): the BPOB filter.
    pub BandPass2 { k1, k2 } = k1 / (s + k1) * s / (s + k2);

    /// Second-order Butterworth low-pass with cut-off ω (rad/s): ω²/(s² + √2 ω s + ω²),
    /// scipy's `butter(2, w, analog=True)`.
    pub ButterworthLowPass2 { w } = butterworth(2, w);

    /// Third-order Butterworth low-pass, scipy's `butter(3, w, analog=True)`.
    pub ButterworthLowPass3 { w } = butterworth(3, w);

    /// Fourth-order Butterworth low-pass, scipy's `butter(4, w, analog=True)`.
    pub ButterworthLowPass4 { w } = butterworth(4, w);

    /// Four-pole Butterworth band-pass, scipy's `butter(2, [w1, w2], 'bandpass', analog=True)`:
    /// the low-pass prototype 1/(p² + √2 p + 1) under p = (s² + w1·w2)/((w2 − w1)·s).
    pub ButterworthBandPass4 { w1, w2 } = butterworth_bandpass(2, w1, w2);
}
