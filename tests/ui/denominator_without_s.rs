use observer_core::transfer_function;

transfer_function! {
    pub Gain { k } = k / 2;
}

fn main() {}
