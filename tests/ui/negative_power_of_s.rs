use observer_core::transfer_function;

transfer_function! {
    pub Inverse { k } = k * s^-1;
}

fn main() {}
