use observer_core::transfer_function;

transfer_function! {
    pub Steep { wc } = bessel(11, wc);
}

fn main() {}
