use observer_core::transfer_function;

transfer_function! {
    pub Empty { k } = ;
}

fn main() {}
