use observer_core::transfer_function;

transfer_function! {
    pub Shadow { s } = 1 / (s + 1);
}

fn main() {}
