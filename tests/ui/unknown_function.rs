use observer_core::transfer_function;

transfer_function! {
    pub Log { k } = k / (s + log(k));
}

fn main() {}
