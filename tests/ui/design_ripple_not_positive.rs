use observer_core::transfer_function;

transfer_function! {
    pub NoRipple { wc } = chebyshev1(4, 0, wc);
    pub NegativeRipple { wc } = chebyshev1(4, -1, wc);
}

fn main() {}
