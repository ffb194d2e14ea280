use observer_core::transfer_function;

transfer_function! {
    pub LowPass { k } = k / (s + w);
}

fn main() {}
