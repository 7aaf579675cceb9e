//! Triangulation of polygon faces read from files (to be written).
