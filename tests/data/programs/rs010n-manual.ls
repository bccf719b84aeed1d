/PROG  RS010N_M
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "antpath";
PROG_SIZE	= 0;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 14;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:  ! antpath 1-10 of 10 ;
   2:  ! CNT100 if safe blend>=125mm ;
   3:  UFRAME_NUM=0 ;
   4:  UTOOL_NUM=1 ;
   5:L P[1] 250mm/sec FINE ;
   6:L P[2] 250mm/sec FINE ;
   7:L P[3] 250mm/sec FINE ;
   8:L P[4] 250mm/sec FINE ;
   9:L P[5] 250mm/sec FINE ;
  10:L P[6] 250mm/sec FINE ;
  11:L P[7] 250mm/sec FINE ;
  12:L P[8] 250mm/sec FINE ;
  13:L P[9] 250mm/sec FINE ;
  14:L P[10] 250mm/sec FINE ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    425.000  mm,	Y =   -325.000  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    572.734  mm,	Y =   -485.869  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[3]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    592.816  mm,	Y =   -490.744  mm,	Z =    325.006  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[4]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    756.371  mm,	Y =   -490.525  mm,	Z =    316.849  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[5]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    772.921  mm,	Y =   -483.997  mm,	Z =    314.760  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[6]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    925.000  mm,	Y =   -325.000  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[7]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    983.649  mm,	Y =    218.121  mm,	Z =    364.060  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[8]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    875.000  mm,	Y =    475.000  mm,	Z =    375.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[9]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1220.791  mm,	Y =    -67.650  mm,	Z =    473.430  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[10]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1225.000  mm,	Y =   -275.000  mm,	Z =    575.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
/END
