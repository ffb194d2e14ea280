use observer_core::transfer_function;

transfer_function! {
    pub Twice { k, k } = k / (s + k);
}

fn main() {}
