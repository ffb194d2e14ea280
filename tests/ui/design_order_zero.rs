use observer_core::transfer_function;

transfer_function! {
    pub Flat { wc } = butterworth(0, wc);
}

fn main() {}
