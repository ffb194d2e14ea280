use observer_core::transfer_function;

transfer_function! {
    pub Improper { k } = s^2 / (s + k);
}

fn main() {}
