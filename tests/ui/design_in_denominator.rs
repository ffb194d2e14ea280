use observer_core::transfer_function;

transfer_function! {
    pub Inverse { wc, k } = k / (s + k) / butterworth(2, wc);
}

fn main() {}
