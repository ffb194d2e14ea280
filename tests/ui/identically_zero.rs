use observer_core::transfer_function;

transfer_function! {
    pub Zero { k } = (k - k) / (s + k);
}

fn main() {}
