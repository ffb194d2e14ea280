use observer_core::transfer_function;

transfer_function! {
    pub Flat { wc } = butterworth(2, wc) * s^2 / wc^2;
}

fn main() {}
