"""Small environments used to test and demonstrate the learners."""
