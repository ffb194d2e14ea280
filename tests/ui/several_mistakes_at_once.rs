use observer_core::transfer_function;

transfer_function! {
    pub Many { k, k } = a / (s + b);
}

fn main() {}
