"""Tests of the attacks on MuJoCo victims: known answers, resume, bad input, the value-difference objective."""
