use observer_core::transfer_function;

transfer_function! {
    pub Variable { n, wc } = butterworth(n, wc);
}

fn main() {}
