use observer_core::transfer_function;

transfer_function! {
    pub Odd { k } = k / (s^1.5 + k);
}

fn main() {}
