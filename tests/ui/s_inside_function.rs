use observer_core::transfer_function;

transfer_function! {
    pub Sqrt { k } = k / (sqrt(s) + k);
}

fn main() {}
