use observer_core::transfer_function;

transfer_function! {
    pub HighPass { k } = s / (s + k);
}

fn main() {}
