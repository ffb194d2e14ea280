use observer_core::transfer_function;

transfer_function! {
    pub Missing { wc } = chebyshev1(4, wc);
    pub SInFrequency { wc } = butterworth(2, wc * s);
}

fn main() {}
