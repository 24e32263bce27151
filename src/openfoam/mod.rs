//! OpenFOAM file I/O (field parser, dictionary writer) and case building.
