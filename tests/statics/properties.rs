//! Properties of the static oracle (filled in below).
