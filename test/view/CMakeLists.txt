# placeholder: tricam-view tests (issue 7)
