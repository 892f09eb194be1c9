# tests of sim/ (owner adds liuw_add_test calls here)
